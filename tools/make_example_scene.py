#!/usr/bin/python3
"""Writes the shipped example scenes, data/examples/grid_city/{scene,prev}.json:
a 4 x 4 grid of signalised four-way junctions (two lanes each way, 3.5 m
lanes, right-hand traffic), the ego heading east towards the centre junction
whose light turns red, about fifty other road users, and the GTRS 8192
vocabulary as candidates. prev.json is the same scene 0.5 s earlier, for EC.

Deterministic (seeded). Regenerate with:
    /usr/bin/python3 tools/make_example_scene.py
The `pdm_closed` reference in these files is a smooth car-following
trajectory written by this script; scenes made by the harness carry the
PDM-Closed planner's output instead.
"""
import json
import math
import os
import random

LANE_W = 3.5
SPACING = 75.0
HALF_J = 10.0  # junction half size
N = 4
SEED = 20261213
OUT = os.path.join(os.path.dirname(__file__), "..", "data", "examples", "grid_city")


def rect_along(p0, p1, left, right):
    """Polygon covering offsets [right, left] (left of the direction p0->p1)."""
    dx, dy = p1[0] - p0[0], p1[1] - p0[1]
    n = math.hypot(dx, dy)
    ux, uy = dx / n, dy / n
    lx, ly = -uy, ux
    return [[p0[0] + lx * right, p0[1] + ly * right], [p1[0] + lx * right, p1[1] + ly * right],
            [p1[0] + lx * left, p1[1] + ly * left], [p0[0] + lx * left, p0[1] + ly * left]]


def offset(p, d, off):
    return [p[0] - d[1] * off, p[1] + d[0] * off]


def bezier(a, c, b, n=12):
    return [[(1 - t) ** 2 * a[0] + 2 * (1 - t) * t * c[0] + t * t * b[0],
             (1 - t) ** 2 * a[1] + 2 * (1 - t) * t * c[1] + t * t * b[1]] for t in [i / n for i in range(n + 1)]]


def buffer_line(pts, half):
    left, right = [], []
    for i, p in enumerate(pts):
        q0 = pts[max(i - 1, 0)]
        q1 = pts[min(i + 1, len(pts) - 1)]
        dx, dy = q1[0] - q0[0], q1[1] - q0[1]
        n = math.hypot(dx, dy)
        lx, ly = -dy / n, dx / n
        left.append([p[0] + lx * half, p[1] + ly * half])
        right.append([p[0] - lx * half, p[1] - ly * half])
    return right + left[::-1]


def r6(v):
    return round(v, 6)


def rounded(obj):
    if isinstance(obj, float):
        return r6(obj)
    if isinstance(obj, list):
        return [rounded(x) for x in obj]
    if isinstance(obj, dict):
        return {k: rounded(v) for k, v in obj.items()}
    return obj


def build_map():
    junction = {(i, j): (i * SPACING, j * SPACING) for i in range(N) for j in range(N)}
    dirs = {"E": (1, 0), "W": (-1, 0), "N": (0, 1), "S": (0, -1)}
    lanes, roadblocks, intersections = [], [], []
    edges = {}  # (from, to) -> edge id
    for (i, j), c in junction.items():
        for name, (dx, dy) in dirs.items():
            to = (i + dx, j + dy)
            if to not in junction:
                continue
            eid = f"e{i}{j}{name}"
            d = (dx, dy)
            start = [c[0] + dx * HALF_J, c[1] + dy * HALF_J]
            end = [junction[to][0] - dx * HALF_J, junction[to][1] - dy * HALF_J]
            edges[((i, j), to)] = (eid, d, start, end)
            roadblocks.append({"id": eid, "connector": False, "polygon": rect_along(start, end, 0.0, -2 * LANE_W)})
            for k in range(2):
                # lane 0 is the rightmost (SUMO's convention)
                off = -(k + 0.5) * LANE_W
                lanes.append({"id": f"{eid}_{k}", "roadblock": eid, "connector": False,
                              "polygon": rect_along(start, end, -k * LANE_W, -(k + 1) * LANE_W),
                              "centerline": [offset(start, d, off), offset(end, d, off)],
                              "speed_limit": 13.89, "successors": []})
    lane_by_id = {l["id"]: l for l in lanes}
    for (i, j), c in junction.items():
        intersections.append({"id": f"j{i}{j}", "polygon": [[c[0] - HALF_J, c[1] - HALF_J], [c[0] + HALF_J, c[1] - HALF_J],
                                                              [c[0] + HALF_J, c[1] + HALF_J], [c[0] - HALF_J, c[1] + HALF_J]]})
        incoming = [(k, v) for k, v in edges.items() if k[1] == (i, j)]
        outgoing = [(k, v) for k, v in edges.items() if k[0] == (i, j)]
        for (_, (ein, din, _, _)) in incoming:
            for (_, (eout, dout, _, _)) in outgoing:
                cross = din[0] * dout[1] - din[1] * dout[0]
                dot = din[0] * dout[0] + din[1] * dout[1]
                if dot == -1:
                    continue  # no U-turns
                kind = "s" if dot == 1 else ("l" if cross > 0 else "r")
                rb = f"c_{ein}_{eout}"
                lane_pairs = [(0, 0), (1, 1)] if kind == "s" else ([(1, 1)] if kind == "l" else [(0, 0)])
                polys = []
                for (kin, kout) in lane_pairs:
                    lin = lane_by_id[f"{ein}_{kin}"]
                    lout = lane_by_id[f"{eout}_{kout}"]
                    a = lin["centerline"][-1]
                    b = lout["centerline"][0]
                    if kind == "s":
                        pts = [a, b]
                        poly = rect_along(a, b, 0.5 * LANE_W, -0.5 * LANE_W)
                    else:
                        # control point: where the two lane lines meet
                        ctrl = [a[0] + din[0] * abs((b[0] - a[0]) * din[0] + (b[1] - a[1]) * din[1]),
                                a[1] + din[1] * abs((b[0] - a[0]) * din[0] + (b[1] - a[1]) * din[1])]
                        pts = bezier(a, ctrl, b)
                        poly = buffer_line(pts, 0.5 * LANE_W)
                    cid = f"{rb}_{kin}"
                    lanes.append({"id": cid, "roadblock": rb, "connector": True, "polygon": poly,
                                  "centerline": pts, "speed_limit": 13.89 if kind == "s" else 8.33,
                                  "successors": [lout["id"]]})
                    lin["successors"].append(cid)
                    polys.append(poly)
                if kind == "s":
                    lin0 = lane_by_id[f"{ein}_0"]["centerline"][-1]
                    lout0 = lane_by_id[f"{eout}_0"]["centerline"][0]
                    rb_poly = rect_along(offset(lin0, din, 0.5 * LANE_W), offset(lout0, din, 0.5 * LANE_W), 0.0, -2 * LANE_W)
                else:
                    rb_poly = polys[0]
                roadblocks.append({"id": rb, "connector": True, "polygon": rb_poly})
    return {"lanes": lanes, "roadblocks": roadblocks, "intersections": intersections,
            "carparks": [], "drivable_areas": []}, edges


def main():
    rng = random.Random(SEED)
    the_map, edges = build_map()
    lanes = {l["id"]: l for l in the_map["lanes"]}
    # Ego: eastbound on the middle row, towards the centre junction (1, 1).
    e_in = "e01E"
    e_out = "e11E"
    y0 = SPACING - 0.5 * LANE_W
    x_junction = SPACING - HALF_J
    x_ego = x_junction - 38.0
    v_ego = 10.0
    route_blocks = [e_in, f"c_{e_in}_{e_out}", e_out]
    centerline = [[float(x), y0, 0.0] for x in range(int(HALF_J), int(2 * SPACING - HALF_J) + 1)]

    # Lights at the centre junction: eastbound connectors turn red at 2.5 s
    # (yellow from 1.5 s); cross traffic (north-south) red, then green at 3.5 s.
    lights = []
    centre_in = [eid for (a, b), (eid, *_rest) in edges.items() if b == (1, 1)]
    for l in the_map["lanes"]:
        if not l["connector"]:
            continue
        src = l["roadblock"].split("_")[1]
        if src not in centre_in:
            continue
        if src.endswith("E") or src.endswith("W"):
            seq = [(0.0, "green"), (1.5, "yellow"), (2.5, "red")]
        else:
            seq = [(0.0, "red"), (3.5, "green")]
        lights.append({"lane": l["id"], "seq": seq})

    # Road users, as (id, type, lane or None, s along lane or (x, y), speed, heading override).
    objects = []

    def on_lane(lane_id, s, speed, oid, otype="vehicle", length=4.6, width=1.85):
        cl = lanes[lane_id]["centerline"]
        a, b = cl[0], cl[-1]
        L = math.hypot(b[0] - a[0], b[1] - a[1])
        ux, uy = (b[0] - a[0]) / L, (b[1] - a[1]) / L
        objects.append({"id": oid, "type": otype, "length": length, "width": width,
                        "x": a[0] + ux * s, "y": a[1] + uy * s, "heading": math.atan2(uy, ux),
                        "vx": ux * speed, "vy": uy * speed})

    # In the ego's lane, ahead and behind; alongside; oncoming.
    ego_s = x_ego - HALF_J
    on_lane(f"{e_in}_0", ego_s + 24.0, 7.0, "lead")
    on_lane(f"{e_in}_0", ego_s - 16.0, 9.0, "follower")
    on_lane(f"{e_in}_1", ego_s + 3.0, 11.0, "alongside")
    on_lane(f"{e_in}_1", ego_s + 30.0, 9.0, "left_lead")
    on_lane("e11W_0", 30.0, 10.0, "oncoming_0")
    on_lane("e11W_1", 55.0, 12.0, "oncoming_1")
    # Queue waiting at the red cross-street light (northbound into (1, 1)).
    lane_length = SPACING - 2 * HALF_J
    for k in range(4):
        on_lane("e10N_0", lane_length - 4.0 - k * 7.0, 0.0, f"queue_{k}")
    # Cyclists on rightmost lanes.
    on_lane("e11E_0", 12.0, 4.5, "cyclist_0", "bicycle", 1.8, 0.7)
    on_lane("e12S_0", 40.0, 5.0, "cyclist_1", "bicycle", 1.8, 0.7)
    # Pedestrians crossing at the centre junction's west crosswalk and walking the kerb.
    objects.append({"id": "ped_cross", "type": "pedestrian", "length": 0.6, "width": 0.6,
                    "x": SPACING - HALF_J - 2.0, "y": SPACING - 9.0, "heading": math.pi / 2,
                    "vx": 0.0, "vy": 1.3})
    for k in range(3):
        objects.append({"id": f"ped_kerb_{k}", "type": "pedestrian", "length": 0.6, "width": 0.6,
                        "x": 40.0 + 12.0 * k, "y": SPACING - 8.5, "heading": 0.0, "vx": 1.2, "vy": 0.0})
    # A parked car and cones on the shoulder.
    objects.append({"id": "parked", "type": "static", "length": 4.5, "width": 1.8,
                    "x": x_ego + 20.0, "y": SPACING - 2 * LANE_W - 1.2, "heading": 0.0, "vx": 0.0, "vy": 0.0})
    for k in range(2):
        objects.append({"id": f"cone_{k}", "type": "static", "length": 0.4, "width": 0.4,
                        "x": x_ego + 27.0 + 2 * k, "y": SPACING - 2 * LANE_W - 0.4, "heading": 0.0, "vx": 0.0, "vy": 0.0})
    # Background traffic on the other lanes of the grid.
    plain = [l for l in the_map["lanes"] if not l["connector"] and not l["id"].startswith(e_in)]
    k = 0
    while len(objects) < 52:
        lane = rng.choice(plain)
        s = rng.uniform(5.0, SPACING - 2 * HALF_J - 5.0)
        speed = rng.choice([0.0, rng.uniform(4.0, 13.0), rng.uniform(8.0, 13.0)])
        on_lane(lane["id"], s, speed, f"veh_{k}")
        k += 1

    def scene(t_shift, token, ego_ahead=0.0, kind="original", vocab="../../vocab/gtrs_8192.npy"):
        """The scene with its now at t_shift (0 or -0.5) relative to the main
        one; `ego_ahead` moves the ego along its lane (a synthetic variant)."""
        ego_x = x_ego + ego_ahead + v_ego * t_shift
        history = []
        for t in [-1.5, -1.0, -0.5, 0.0]:
            history.append({"t": t, "x": ego_x + v_ego * t, "y": y0, "heading": 0.0,
                            "vx": v_ego, "vy": 0.0, "ax": 0.0, "ay": 0.0})
        objs = []
        for o in objects:
            states = []
            for kk in range(9):
                t = 0.5 * kk
                tt = t + t_shift
                states.append({"t": t, "x": o["x"] + o["vx"] * tt, "y": o["y"] + o["vy"] * tt,
                               "heading": o["heading"], "vx": o["vx"], "vy": o["vy"]})
            objs.append({"id": o["id"], "type": o["type"], "length": o["length"], "width": o["width"],
                         "states": states})
        tls = []
        for l in lights:
            states = []
            for kk in range(9):
                t = 0.5 * kk
                state = [s for (ts, s) in l["seq"] if ts <= t + t_shift + 1e-9]
                states.append({"t": t, "state": state[-1] if state else l["seq"][0][1]})
            tls.append({"lane": l["lane"], "states": states})
        # The human slows behind the lead car and stops for the light.
        def follow(decel):
            poses = []
            for kk in range(1, 9):
                t = 0.5 * kk
                tt = min(t, v_ego / decel)
                poses.append([v_ego * tt - 0.5 * decel * tt * tt, 0.0, 0.0])
            return {"interval": 0.5, "poses": poses}
        return {
            "format": "epdms-scene/1", "token": token, "kind": kind, "dt": 0.1, "horizon_steps": 40,
            "ego": {"x": ego_x, "y": y0, "heading": 0.0, "vx": v_ego, "vy": 0.0, "ax": 0.0, "ay": 0.0,
                    "steering_angle": 0.0,
                    "vehicle": {"width": 2.297, "front_length": 4.049, "rear_length": 1.127, "wheel_base": 3.089}},
            "history": history,
            "map": the_map,
            "route": {"roadblocks": route_blocks, "centerline": centerline},
            "objects": objs,
            "traffic_lights": tls,
            "candidates": {"interval": 0.1, "npy": vocab},
            "human": follow(2.6) if kind == "original" else None,
            "pdm_closed": follow(2.4),
        }

    def write(path, data):
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            json.dump(rounded(data), f, indent=None, separators=(",", ":"))
            f.write("\n")

    write(os.path.join(OUT, "scene.json"), scene(0.0, "grid_city_t0"))
    write(os.path.join(OUT, "prev.json"), scene(-0.5, "grid_city_t0_prev"))
    # A synthetic variant at the junction mouth, for the parity fixtures.
    parity = os.path.join(os.path.dirname(__file__), "..", "tests", "fixtures", "parity")
    vocab = "../../../data/vocab/gtrs_8192.npy"
    write(os.path.join(parity, "mouth.json"), scene(0.0, "grid_city_mouth", 30.0, "synthetic", vocab))
    write(os.path.join(parity, "mouth_prev.json"), scene(-0.5, "grid_city_mouth_prev", 30.0, "synthetic", vocab))


if __name__ == "__main__":
    main()
