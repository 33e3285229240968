#!/usr/bin/python3
"""Chooses the handover time of every Bologna scenario inside the district.

Runs the Bologna network with its demand in SUMO (TraCI, Debian's
sumo-tools), with the harness's options (0.1 s steps, the suite's seed,
collisions warned, no teleports), and for each ego of suites/bologna.json
picks the first t0 on the 0.5 s grid at which (an ego that never meets
them is replaced by the next private car in from the same entry road)
  - the ego has left its entry road (its route index is at least 1) and has
    driven at least 8 s;
  - it is approaching a junction (at most 40 m before the end of its lane,
    where the lane ends at a junction with three or more roads) or is inside
    one (on an internal lane);
  - at least 6 other vehicles are within 50 m (4 for an ego that never
    meets 6);
  - it stays in the network for another 20 s (15 s of closed loop and the
    4-s horizon).
It then rewrites t0_s, the junction tags and the description of the suite.

    /usr/bin/python3 scenarios/networks/make_bologna_suite.py [--dry-run]
"""
import argparse
import json
import math
import os
import sys

sys.path.append(os.environ.get("SUMO_HOME", "/usr/share/sumo") + "/tools")
import sumolib  # noqa: E402
import traci  # noqa: E402
import traci.constants as tc  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
SUITE = os.path.join(HERE, "..", "suites", "bologna.json")
GRID_S = 0.5
MIN_DRIVEN_S = 8.0
APPROACH_M = 40.0
NEIGHBOUR_RADIUS_M = 50.0
MIN_NEIGHBOURS = (6, 4)  # the first that an ego meets; 4 where traffic is thin
REMAINING_S = 20.0


def junction_kind(net, node_id):
    node = net.getNode(node_id)
    legs = {e.getID() for e in node.getIncoming() + node.getOutgoing()}
    if len(legs) < 3:
        return None
    t = node.getType()
    if t.startswith("traffic_light"):
        return "signalised"
    if "roundabout" in t or any(e.getFunction() == "roundabout" for e in node.getIncoming()):
        return "roundabout"
    return "priority-junction"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dry-run", action="store_true")
    args = ap.parse_args()
    suite = json.load(open(SUITE))
    d = suite["defaults"]
    base = os.path.dirname(SUITE)
    net_file = os.path.normpath(os.path.join(base, d["net"]))
    net = sumolib.net.readNet(net_file, withInternal=True)
    roundabout_nodes = set()
    for r in net.getRoundabouts():
        roundabout_nodes.update(r.getNodes())
    # Each scenario's ego, then up to three alternates: the next private cars
    # in from the same entry road, for an ego that never meets the criteria.
    departs = []
    for path in d["routes"]:
        for veh in sumolib.xml.parse_fast(os.path.normpath(os.path.join(base, path)), "vehicle",
                                          ["depart", "type", "id"]):
            departs.append((float(veh.depart), veh.id, veh.type))
    departs.sort()
    candidates = {}  # scenario index -> [vehicle ids], the original first
    for i, sc in enumerate(suite["scenarios"]):
        ego = sc["ego"]["vehicle_id"]
        prefix = ego.split("_")[0]
        t_ego = next(t for t, v, _ in departs if v == ego)
        alts = [v for t, v, kind in departs if t > t_ego and kind == "private" and v.split("_")[0] == prefix][:3]
        candidates[i] = [ego] + alts
    egos = {v: i for i, vs in candidates.items() for v in vs}
    scheduled = {v: t for t, v, _ in departs if v in egos}
    cmd = ["sumo", "-n", net_file,
           "-r", ",".join(os.path.normpath(os.path.join(base, p)) for p in d["routes"]),
           "-a", ",".join(os.path.normpath(os.path.join(base, p)) for p in d["additional"]),
           "--step-length", "0.1", "--seed", str(d["seed"]), "--collision.action", "warn",
           "--time-to-teleport", "-1", "--no-step-log", "true", "--no-warnings", "true",
           "--xml-validation", "never", "--begin", "0"]
    traci.start(cmd)
    departed = {}
    chosen = {}
    pending = {}  # ego -> (t0, kind, neighbours) waiting for the 20-s check
    last_depart = max(float(s["t0_s"]) for s in suite["scenarios"]) + 200.0
    step = 0
    keys = [(v, m) for v in egos for m in MIN_NEIGHBOURS]
    while len(chosen) < len(keys) and traci.simulation.getMinExpectedNumber() > 0:
        traci.simulationStep()
        step += 1
        t = round(step * 0.1, 1)
        for v in traci.simulation.getDepartedIDList():
            # Only egos inserted on time (SUMO delays a blocked insertion).
            if v in egos and -0.05 < t - scheduled[v] < 0.15:  # within one 0.1-s step
                departed[v] = t
                traci.vehicle.subscribeContext(v, tc.CMD_GET_VEHICLE_VARIABLE, NEIGHBOUR_RADIUS_M,
                                               [tc.VAR_POSITION])
        arrived = set(traci.simulation.getArrivedIDList())
        for key in list(pending):
            if key[0] in arrived:
                del pending[key]  # left too early: look for a later t0
            elif t >= pending[key][0] + REMAINING_S:
                chosen[key] = pending.pop(key)
        if abs(t / GRID_S - round(t / GRID_S)) > 1e-6:
            continue
        for v, t_dep in departed.items():
            todo = [m for m in MIN_NEIGHBOURS if (v, m) not in chosen and (v, m) not in pending]
            if not todo or v in arrived or t - t_dep < MIN_DRIVEN_S:
                continue
            if v not in traci.vehicle.getIDList():
                continue
            if traci.vehicle.getRouteIndex(v) < 1:
                continue
            lane = traci.vehicle.getLaneID(v)
            kind = None
            if lane.startswith(":"):
                node = lane[1:].rsplit("_", 2)[0]
                kind = junction_kind(net, node) if net.hasNode(node) else None
            else:
                ln = net.getLane(lane)
                if ln.getLength() - traci.vehicle.getLanePosition(v) <= APPROACH_M:
                    node = ln.getEdge().getToNode().getID()
                    kind = junction_kind(net, node)
                    if node in roundabout_nodes and kind:
                        kind = "roundabout"
            if not kind:
                continue
            ctx = traci.vehicle.getContextSubscriptionResults(v) or {}
            neighbours = len([o for o in ctx if o != v])
            for m in todo:
                if neighbours >= m:
                    pending[(v, m)] = (t, kind, neighbours)
        if t > last_depart + 600:
            break
    traci.close()
    picks = {}  # scenario index -> (vehicle, (t0, kind, neighbours))
    for i, vs in candidates.items():
        for m in MIN_NEIGHBOURS:
            found = [v for v in vs if (v, m) in chosen]
            if found:
                picks[i] = (found[0], chosen[(found[0], m)])
                break
    missing = [suite["scenarios"][i]["name"] for i in candidates if i not in picks]
    if missing:
        sys.exit("no handover inside the district found for: " + ", ".join(missing))
    for i, (v, (t0, kind, n)) in sorted(picks.items(), key=lambda kv: kv[1][1][0]):
        sc = suite["scenarios"][i]
        print(f"{sc['name']} -> {v}: t0 {t0:.1f} s (was {sc['t0_s']}), {kind}, {n} vehicles within 50 m")
    if args.dry_run:
        return
    for i, s in enumerate(suite["scenarios"]):
        v, (t0, kind, _) = picks[i]
        s["name"] = "bologna-" + v
        s["ego"]["vehicle_id"] = v
        s["t0_s"] = t0
        s["tags"] = [tag for tag in s["tags"] if tag.startswith("from-") or tag in ("real-world", "bologna")]
        s["tags"].insert(2, kind)
    suite["description"] = (
        "Real-world scenes: the Andrea Costa district of Bologna with its calibrated rush-hour demand "
        "(DLR-TS/sumo-scenarios, EPL-2.0). Each ego is a passenger car of acosta.rou.xml, coming in on one "
        "of the district's nine entry roads; it is taken over inside the district, at the first time on "
        "the 0.5 s grid, at least 8 s after its departure and past its entry road, when it is within 40 m "
        "of a junction of three or more roads (or inside one) with at least 6 other vehicles within 50 m, "
        "and stays in the network for another 20 s (scenarios/networks/make_bologna_suite.py).")
    with open(SUITE, "w") as f:
        f.write(format_suite(suite))


def format_suite(suite):
    # One scenario a line, as the file was written by hand.
    head = {k: v for k, v in suite.items() if k != "scenarios"}
    lines = ["{"]
    for k, v in head.items():
        if k == "defaults":
            lines.append('  "defaults": {')
            items = list(v.items())
            for i, (dk, dv) in enumerate(items):
                lines.append(f'    {json.dumps(dk)}: {json.dumps(dv)}' + ("," if i + 1 < len(items) else ""))
            lines.append("  },")
        else:
            lines.append(f"  {json.dumps(k)}: {json.dumps(v)},")
    lines.append('  "scenarios": [')
    for i, s in enumerate(suite["scenarios"]):
        lines.append("    " + json.dumps(s) + ("," if i + 1 < len(suite["scenarios"]) else ""))
    lines.append("  ]")
    lines.append("}")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()
