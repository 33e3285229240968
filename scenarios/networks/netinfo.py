"""The parts of a SUMO .net.xml that the demand generator and suite authors
need: normal edges, their lanes, and which edge follows which with what turn.

As a script it prints the edges of a route that starts on FIRST_EDGE and
takes the given turns at successive junctions (s straight, l left, r right;
SUMO's partial turns L and R count as l and r):

    /usr/bin/python3 netinfo.py grid3/grid3.net.xml A1B1 l s
    /usr/bin/python3 netinfo.py grid3/grid3.net.xml --edges   # every edge, lanes, length
"""

import sys
import xml.etree.ElementTree as ET
from collections import deque

_SPECIAL = ("internal", "crossing", "walkingarea")


class Net:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.edges = {}  # id -> {"from", "to", "lanes": [{"allow", "disallow", "length"}]}
        self.next = {}   # edge id -> {next edge id: turn ('s', 'l', 'r', 't', 'L', 'R')}
        for e in root.findall("edge"):
            if e.get("function") in _SPECIAL:
                continue
            lanes = [{"allow": (l.get("allow") or "").split(),
                      "disallow": (l.get("disallow") or "").split(),
                      "length": float(l.get("length"))} for l in e.findall("lane")]
            self.edges[e.get("id")] = {"from": e.get("from"), "to": e.get("to"), "lanes": lanes}
        for c in root.findall("connection"):
            a, b = c.get("from"), c.get("to")
            if a in self.edges and b in self.edges:
                self.next.setdefault(a, {}).setdefault(b, c.get("dir"))

    def length(self, edge):
        return max(l["length"] for l in self.edges[edge]["lanes"])

    def permits(self, edge, vclass):
        for lane in self.edges[edge]["lanes"]:
            if lane["allow"]:
                if vclass in lane["allow"] or "all" in lane["allow"]:
                    return True
            elif vclass not in lane["disallow"] and "all" not in lane["disallow"]:
                return True
        return False

    def turn(self, edge, direction):
        """The edge after `edge` when turning `direction` ('s', 'l', 'r')."""
        for nxt, d in sorted(self.next.get(edge, {}).items()):
            if d.lower() == direction and d != "t":
                return nxt
        raise KeyError(f"no '{direction}' turn after edge {edge}")

    def route(self, first, turns):
        edges = [first]
        for t in turns:
            edges.append(self.turn(edges[-1], t))
        return edges

    def path(self, a, b):
        """Fewest-edges route from a to b by car connections, or None."""
        prev = {a: None}
        queue = deque([a])
        while queue:
            e = queue.popleft()
            if e == b:
                out = []
                while e is not None:
                    out.append(e)
                    e = prev[e]
                return out[::-1]
            for nxt in sorted(self.next.get(e, {})):
                if nxt not in prev:
                    prev[nxt] = e
                    queue.append(nxt)
        return None


def main(argv):
    if len(argv) < 3:
        print(__doc__)
        return 2
    net = Net(argv[1])
    if argv[2] == "--edges":
        for eid in sorted(net.edges):
            e = net.edges[eid]
            print(eid, e["from"], "->", e["to"], f"{len(e['lanes'])} lanes {net.length(eid):.1f} m",
                  " ".join(f"{n}:{d}" for n, d in sorted(net.next.get(eid, {}).items())))
        return 0
    try:
        edges = net.route(argv[2], argv[3:])
    except KeyError as e:
        print(e.args[0], file=sys.stderr)
        return 1
    print(" ".join(edges), f"({sum(net.length(e) for e in edges):.0f} m)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
