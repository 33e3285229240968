"""Writes the demand (.rou.xml) of every synthetic network under
scenarios/networks. Deterministic: flows insert at a fixed `period` from a
fixed `begin`; trips have fixed departs; the choices made here (trip
headways, origin-destination pairs on the spider and random networks) come
from random.Random with fixed seeds. Vehicle types live in vtypes.add.xml.
Run by make_networks.sh:

    /usr/bin/python3 make_demand.py
"""

import os
import random

from netinfo import Net

END_S = 3600        # every flow runs for the first simulated hour
TRIPS_END_S = 1200  # random-headway trips: the first 20 minutes


class Demand:
    """Route-file elements, written sorted by departure as SUMO wants."""

    def __init__(self, about):
        self.about = about
        self.items = []

    def _add(self, begin, xml):
        self.items.append((round(begin, 1), len(self.items), xml))

    def flow(self, fid, frm, to, begin, period, vtype="cars", lane="best", speed="max"):
        begin = round(begin % period, 1)
        self._add(begin, f'    <flow id="{fid}" type="{vtype}" begin="{begin:.1f}" end="{END_S}" '
                         f'period="{period:.1f}" from="{frm}" to="{to}" departLane="{lane}" '
                         f'departSpeed="{speed}"/>')

    def arrivals(self, tid, frm, to, per_hour, seed, lane="best", end=TRIPS_END_S):
        """Trips with random (exponential, at least 1.5 s) headways drawn with a
        fixed seed: irregular gaps, as gap acceptance needs, and fixed departs."""
        rng = random.Random(seed)
        t, n = 0.0, 0
        while True:
            t += max(1.5, rng.expovariate(per_hour / 3600.0))
            if t >= end:
                break
            self._add(t, f'    <trip id="{tid}.{n}" type="cars" depart="{t:.1f}" from="{frm}" '
                         f'to="{to}" departLane="{lane}" departSpeed="max"/>')
            n += 1

    def blocker(self, vid, edge, lane, pos, depart=0.0):
        """A car standing on `edge` lane `lane` at `pos` m for the whole hour."""
        self._add(depart, f'    <vehicle id="{vid}" type="blocker" depart="{depart:.1f}" '
                          f'departLane="{lane}" departPos="{pos:.1f}" departSpeed="0">'
                          f'<route edges="{edge}"/><stop lane="{edge}_{lane}" endPos="{pos:.1f}" '
                          f'duration="{END_S}"/></vehicle>')

    def walkers(self, pid, frm, to, begin, period):
        begin = round(begin % period, 1)
        self._add(begin, f'    <personFlow id="{pid}" begin="{begin:.1f}" end="{END_S}" '
                         f'period="{period:.1f}"><walk from="{frm}" to="{to}"/></personFlow>')

    def write(self, path):
        lines = ['<?xml version="1.0" encoding="UTF-8"?>',
                 f"<!-- {self.about} Written by make_demand.py; do not edit. -->", "<routes>"]
        lines += [xml for _, _, xml in sorted(self.items)]
        lines.append("</routes>")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")


# ---- netgenerate grids: columns A, B, ... west to east, rows 0, 1, ... south
# to north, fringe nodes left<row>, right<row>, bottom<col>, top<col>.

def grid_sides(cols, rows):
    letters = [chr(ord("A") + i) for i in range(cols)]
    last_col, last_row = letters[-1], rows - 1
    entries = {
        "W": [f"left{j}A{j}" for j in range(rows)],
        "E": [f"right{j}{last_col}{j}" for j in range(rows)],
        "S": [f"bottom{i}{letters[i]}0" for i in range(cols)],
        "N": [f"top{i}{letters[i]}{last_row}" for i in range(cols)],
    }
    exits = {
        "W": [f"A{j}left{j}" for j in range(rows)],
        "E": [f"{last_col}{j}right{j}" for j in range(rows)],
        "S": [f"{letters[i]}0bottom{i}" for i in range(cols)],
        "N": [f"{letters[i]}{last_row}top{i}" for i in range(cols)],
    }
    return entries, exits


OPPOSITE = {"W": "E", "E": "W", "S": "N", "N": "S"}
PERPENDICULAR = {"W": ("S", "N"), "E": ("N", "S"), "S": ("E", "W"), "N": ("W", "E")}


def grid_flows(d, cols, rows, straight_s, turn_s, vtype="cars", prefix="f"):
    """From every fringe entry: straight across, and to one exit on each
    perpendicular side."""
    entries, exits = grid_sides(cols, rows)
    k = 0
    for side in "WESN":
        for idx, entry in enumerate(entries[side]):
            d.flow(f"{prefix}_{entry}_s", entry, exits[OPPOSITE[side]][idx], 1.7 * k, straight_s,
                   vtype)
            for n, perp in enumerate(PERPENDICULAR[side]):
                target = exits[perp][(idx + n) % len(exits[perp])]
                d.flow(f"{prefix}_{entry}_{perp}", entry, target, 2.3 * k + 5 * n, turn_s, vtype)
            k += 1


def grid_bikes(d, cols, rows, period_s, sides="WESN"):
    """Cyclists riding straight across from every fringe entry of `sides`."""
    entries, exits = grid_sides(cols, rows)
    k = 0
    for side in sides:
        for idx, entry in enumerate(entries[side]):
            d.flow(f"bike_{entry}", entry, exits[OPPOSITE[side]][idx], 3.1 * k, period_s, "bike",
                   lane="best", speed="desired")
            k += 1


def junction_walkers(d, net, period_s, junctions):
    """At each junction: from every approach to every other arm's sidewalk,
    so that pedestrians cross each arm."""
    k = 0
    for j in junctions:
        incoming = sorted(e for e, v in net.edges.items() if v["to"] == j)
        outgoing = sorted(e for e, v in net.edges.items() if v["from"] == j)
        for a in incoming:
            for b in outgoing:
                if net.edges[b]["to"] == net.edges[a]["from"]:
                    continue  # back along the same road
                d.walkers(f"ped_{a}_{b}", a, b, 7.3 * k, period_s)
                k += 1


def random_flows(d, net, seed, count, periods, min_edges=3):
    rng = random.Random(seed)
    cars = sorted(e for e in net.edges if net.permits(e, "passenger"))
    made = 0
    while made < count:
        a, b = rng.choice(cars), rng.choice(cars)
        route = net.path(a, b)
        if not route or len(route) < min_edges:
            continue
        d.flow(f"f{made}", a, b, rng.uniform(0, 30), rng.choice(periods))
        made += 1


def net_of(name):
    return Net(os.path.join(name, f"{name}.net.xml"))


def main():
    os.chdir(os.path.dirname(os.path.abspath(__file__)))

    # ---- default suite
    d = Demand("grid3: background traffic from every fringe road.")
    grid_flows(d, 3, 3, straight_s=15, turn_s=45)
    d.write("grid3/flows.rou.xml")

    d = Demand("grid3: heavy flows into junction B1 from all four sides (queues).")
    for i, (a, b, p) in enumerate([("left1A1", "C1right1", 3.0), ("left1A1", "B2top1", 9.0),
                                   ("right1C1", "A1left1", 4.0), ("bottom1B0", "B2top1", 3.5),
                                   ("top1B2", "B0bottom1", 4.0), ("top1B2", "C1right1", 10.0)]):
        d.flow(f"dense{i}", a, b, 1.1 * i, p)
    d.write("grid3/dense.rou.xml")

    d = Demand("grid3: cars standing in a lane all hour.")
    d.blocker("blocker_A1B1", "A1B1", 0, 120.0)
    d.blocker("blocker_B0B1", "B0B1", 0, 110.0)
    d.blocker("blocker_C1B1", "C1B1", 0, 125.0)
    d.blocker("blocker_B2B1", "B2B1", 1, 115.0)
    d.write("grid3/blocked.rou.xml")

    d = Demand("grid3: cyclists in the right lane along row 1 and column B.")
    for i, (a, b, p) in enumerate([("left1A1", "C1right1", 12.0), ("right1C1", "A1left1", 15.0),
                                   ("bottom1B0", "B2top1", 14.0), ("top1B2", "B0bottom1", 16.0)]):
        d.flow(f"bike{i}", a, b, 2.0 * i, p, "bike", lane="0", speed="desired")
    d.write("grid3/bikes.rou.xml")

    d = Demand("spider: seeded random origin-destination flows.")
    random_flows(d, net_of("spider"), seed=112, count=40, periods=[30.0, 45.0, 60.0])
    d.write("spider/flows.rou.xml")

    crossings = net_of("crossings")
    d = Demand("crossings: cars from every fringe road.")
    grid_flows(d, 3, 2, straight_s=25, turn_s=60)
    d.write("crossings/cars.rou.xml")
    d = Demand("crossings: pedestrians crossing every arm of every junction.")
    junction_walkers(d, crossings, 150.0, ["A0", "A1", "B0", "B1", "C0", "C1"])
    d.write("crossings/persons.rou.xml")
    d = Demand("crossings: cyclists riding straight across the town.")
    grid_bikes(d, 3, 2, 30.0)
    d.write("crossings/bikes.rou.xml")

    # Unsignalised junctions and merges get random-headway arrivals: strictly
    # periodic flows leave the same gaps for ever, which a minor road may never
    # accept. No traffic comes out of the north arm: opposite minor-road
    # movements can wait for each other for ever in SUMO's junction model.
    d = Demand("priority: busy major road W-E, minor road traffic from the south.")
    for i, (a, b, per_hour) in enumerate([
            ("WC", "CE", 500), ("EC", "CW", 450), ("WC", "CN", 60), ("WC", "CS", 50),
            ("EC", "CS", 70), ("EC", "CN", 50), ("SC", "CN", 80), ("SC", "CW", 70),
            ("SC", "CE", 60)]):
        d.arrivals(f"t_{a}_{b}", a, b, per_hour, seed=300 + i)
    d.write("priority/trips.rou.xml")

    d = Demand("merge: dense main carriageway, steady ramp traffic.")
    d.arrivals("main_r", "main_in", "main_out", 1100, seed=310, lane="0")
    d.arrivals("main_l", "main_in", "main_out", 1300, seed=311, lane="1")
    d.arrivals("ramp", "ramp", "main_out", 500, seed=312, lane="0")
    d.write("merge/trips.rou.xml")

    d = Demand("lanedrop: both lanes busy before the zipper.")
    d.arrivals("right", "two", "one", 750, seed=320, lane="0")
    d.arrivals("left", "two", "one", 650, seed=321, lane="1")
    d.write("lanedrop/trips.rou.xml")

    # ---- training suite
    d = Demand("train_grid4: background traffic from every fringe road.")
    grid_flows(d, 4, 4, straight_s=14, turn_s=40)
    d.write("train_grid4/flows.rou.xml")
    d = Demand("train_grid4: heavy flows into junctions B2 and C1 (queues).")
    for i, (a, b, p) in enumerate([("left2A2", "D2right2", 3.0), ("bottom1B0", "B3top1", 3.5),
                                   ("right1D1", "A1left1", 3.0), ("top2C3", "C0bottom2", 3.5),
                                   ("left2A2", "C3top2", 9.0), ("right1D1", "B0bottom1", 9.0)]):
        d.flow(f"dense{i}", a, b, 1.3 * i, p)
    d.write("train_grid4/dense.rou.xml")
    d = Demand("train_grid4: cars standing in a lane all hour.")
    d.blocker("blocker_B1C1", "B1C1", 0, 100.0)
    d.blocker("blocker_C2C1", "C2C1", 0, 90.0)
    d.blocker("blocker_A2B2", "A2B2", 1, 110.0)
    d.write("train_grid4/blocked.rou.xml")
    d = Demand("train_grid4: cyclists along rows 1 and 2.")
    for i, (a, b, p) in enumerate([("left1A1", "D1right1", 14.0), ("right2D2", "A2left2", 13.0)]):
        d.flow(f"bike{i}", a, b, 3.0 * i, p, "bike", lane="0", speed="desired")
    d.write("train_grid4/bikes.rou.xml")

    d = Demand("train_spider: seeded random origin-destination flows.")
    random_flows(d, net_of("train_spider"), seed=122, count=55, periods=[20.0, 30.0, 40.0])
    d.write("train_spider/flows.rou.xml")

    d = Demand("train_rand: seeded random origin-destination flows.")
    random_flows(d, net_of("train_rand"), seed=123, count=70, periods=[20.0, 30.0, 45.0])
    d.write("train_rand/flows.rou.xml")

    town = net_of("train_town")
    d = Demand("train_town: cars from every fringe road.")
    grid_flows(d, 4, 2, straight_s=22, turn_s=55)
    d.write("train_town/cars.rou.xml")
    d = Demand("train_town: pedestrians crossing every arm of every junction.")
    junction_walkers(d, town, 170.0, ["A0", "A1", "B0", "B1", "C0", "C1", "D0", "D1"])
    d.write("train_town/persons.rou.xml")
    d = Demand("train_town: cyclists riding across the town west-east and east-west.")
    grid_bikes(d, 4, 2, 25.0, sides="WE")
    d.write("train_town/bikes.rou.xml")

    # As on `priority`: random headways, and the north arm of X only takes traffic.
    d = Demand("train_tee: busy major road, traffic into and out of the side roads.")
    for i, (a, b, per_hour) in enumerate([
            ("WT", "XE", 550), ("EX", "TW", 500), ("WT", "TTS", 70), ("EX", "TTS", 60),
            ("TST", "TW", 90), ("TST", "XE", 80), ("XSX", "XXN", 70), ("XSX", "TW", 60),
            ("WT", "XXN", 60), ("EX", "XXS", 60)]):
        d.arrivals(f"t_{a}_{b}", a, b, per_hour, seed=400 + i)
    d.write("train_tee/trips.rou.xml")

    d = Demand("train_merge: three busy lanes, ramp traffic, lane drop at d.")
    d.arrivals("main_0", "mw_in", "mw_out", 1000, seed=410, lane="0")
    d.arrivals("main_1", "mw_in", "mw_out", 1300, seed=411, lane="1")
    d.arrivals("main_2", "mw_in", "mw_out", 1100, seed=412, lane="2")
    d.arrivals("ramp", "mw_ramp", "mw_out", 600, seed=413, lane="0")
    d.write("train_merge/trips.rou.xml")


if __name__ == "__main__":
    main()
