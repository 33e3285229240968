#!/usr/bin/python3
"""An independent transcription of NAVSIM v2's scoring path in Python
(NumPy, SciPy, Shapely: Debian's python3-numpy, python3-scipy,
python3-shapely), used only to make parity fixtures for the C++ engine. It
follows NAVSIM's own formulation step by step (pdm_simulator, batch_lqr,
batch_kinematic_bicycle, pdm_scorer, pdm_comfort_metrics, pdm_score's human
filter, scene_aggregator's EC), with shapely predicates for geometry and
scipy.signal.savgol_filter for comfort, and reads `epdms-scene/1` files.

    /usr/bin/python3 tools/navsim_reference.py SCENE.json [--prev PREV.json]
        [--every K] > out.json

prints {"token", "indices", "candidates": [{nc, dac, ddc, tlc, ep, ttc, lk, hc, ec, epdms}]}
for candidates 0, K, 2K, ...
"""
import argparse
import json
import math
import os

import numpy as np
from scipy.signal import savgol_filter
from shapely.geometry import LineString, Point, Polygon
from shapely.vectorized import contains

DT = 0.1
N_STATES = 41
WHEEL_BASE = 3.089
HORIZON = 10
# Pacifica
WIDTH, FRONT, REAR = 2.297, 4.049, 1.127
HALF_LENGTH = (FRONT + REAR) / 2
HALF_WIDTH = WIDTH / 2
REAR_TO_CENTER = (FRONT - REAR) / 2


def normalize(a):
    return np.arctan2(np.sin(a), np.cos(a))


def principal_value(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


# ---------------------------------------------------------------- simulation
def fit_profiles(poses):
    d = np.diff(poses, axis=0)
    xy, dh = d[:, :2], normalize(d[:, 2])
    m = len(xy)
    y = xy.reshape(-1)
    col = np.zeros(2 * m)
    col[0::2] = np.cos(poses[:-1, 2])
    col[1::2] = np.sin(poses[:-1, 2])
    a = np.repeat(col[:, None] * DT**2, m, axis=1)
    a[:, 0] = col * DT
    mask = np.repeat(np.triu(np.ones((m, m), dtype=bool), k=1), 2, axis=0)
    a[mask] = 0.0
    band = np.zeros((m - 2, m - 1))
    band[:, 1:] += np.eye(m - 2)
    band[:, :-1] -= np.eye(m - 2)
    r = np.hstack([np.zeros((m - 2, 1)), band])
    x = np.linalg.pinv(a.T @ a + 1e-4 * r.T @ r) @ a.T @ y
    velocity = x[0] + np.concatenate([[0.0], np.cumsum(x[1:] * DT)])
    ak = np.tri(m)
    ak[:, 0] = velocity * DT
    ak[1:, 1:] *= (velocity[1:] * DT**2)[:, None]
    q = 1e-2 * np.eye(m)
    q[0, 0] = 1e-10
    xk = np.linalg.pinv(ak.T @ ak + q) @ ak.T @ dh
    curvature = xk[0] + np.concatenate([[0.0], np.cumsum(xk[1:] * DT)])
    return velocity, curvature


COLUMNS = ["x", "y", "heading", "vx", "vy", "ax", "ay", "steering", "steering_rate", "yaw_rate", "yaw_acc"]


def track(ego, poses):
    """ego: [x, y, heading, vx, vy, ax, ay]; poses (41, 3) global -> (41, 11)."""
    velocity, curvature = fit_profiles(poses)
    m = len(velocity)
    s = np.zeros((41, 11))
    s[0, :7] = ego
    for k in range(40):
        cur = s[k]
        ref_idx = min(k + HORIZON, m - 1)
        v_ref = velocity[ref_idx]
        v = cur[3]
        if v_ref <= 0.2 and v <= 0.2:
            accel = -0.5 * (v - v_ref)
            steer_rate = 0.0
        else:
            b_lon = HORIZON * DT
            accel = (-1 / (b_lon * 10.0 * b_lon + 1.0)) * b_lon * 10.0 * (v - v_ref)
            vp = v + np.concatenate([[0.0], np.cumsum(np.repeat(accel * DT, HORIZON))])[:HORIZON]
            kp = np.zeros(HORIZON)
            length = ref_idx - k
            kp[:length] = curvature[k:ref_idx]
            kp[length:] = curvature[ref_idx]
            hr = poses[k, 2]
            ex, ey = cur[0] - poses[k, 0], cur[1] - poses[k, 1]
            x0 = np.array([-ex * np.sin(hr) + ey * np.cos(hr), normalize(cur[2] - hr), cur[7]])
            A, B, g = np.eye(3), np.zeros((3, 1)), np.zeros(3)
            inp = np.array([[0.0], [0.0], [DT]])
            for j in range(HORIZON):
                M = np.eye(3)
                M[0, 1] = vp[j] * DT
                M[1, 2] = vp[j] * DT / WHEEL_BASE
                aff = np.array([0.0, -vp[j] * kp[j] * DT, 0.0])
                A = M @ A
                B = M @ B + inp
                g = M @ g + aff
            e = A @ x0 + g
            e[1:] = np.arctan2(np.sin(e[1:]), np.cos(e[1:]))
            Q = np.diag([1.0, 10.0, 0.0])
            btq = B.T @ Q
            steer_rate = float((-1 / (btq @ B + 1.0)) * (btq @ e))
        acc0, st0 = cur[5], cur[7]
        ideal_st = DT * steer_rate + st0
        upd_acc = DT / (DT + 0.2) * (accel - acc0) + acc0
        upd_st = DT / (DT + 0.05) * (ideal_st - st0) + st0
        upd_rate = (upd_st - st0) / DT
        nxt = s[k + 1]
        nxt[0] = cur[0] + v * np.cos(cur[2]) * DT
        nxt[1] = cur[1] + v * np.sin(cur[2]) * DT
        nxt[2] = principal_value(cur[2] + v * np.tan(st0) / WHEEL_BASE * DT)
        nxt[3] = v + upd_acc * DT
        nxt[4] = 0.0
        nxt[5] = upd_acc
        nxt[6] = 0.0
        nxt[7] = np.clip(st0 + upd_rate * DT, -np.pi / 3, np.pi / 3)
        nxt[8] = upd_rate
        nxt[9] = nxt[3] * np.tan(nxt[7]) / WHEEL_BASE
        nxt[10] = (nxt[9] - cur[9]) / DT
    return s


def interpolate(ego_pose, local, interval):
    """Planner output (P, 3) in the ego frame -> 41 global poses (linear, short arc)."""
    x0, y0, h0 = ego_pose
    c, s = math.cos(h0), math.sin(h0)
    knots = [np.array([x0, y0, h0])]
    for lx, ly, lh in local:
        knots.append(np.array([x0 + c * lx - s * ly, y0 + s * lx + c * ly, h0 + lh]))
    times = np.arange(len(knots)) * interval
    out = []
    for i in range(N_STATES):
        t = i * DT
        k = min(int(np.searchsorted(times, t + 1e-9, side="right")) - 1, len(knots) - 2)
        f = (t - times[k]) / interval
        a, b = knots[k], knots[k + 1]
        out.append([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * normalize(b[2] - a[2])])
    return np.array(out)


# ---------------------------------------------------------------- scene
class Context:
    def __init__(self, scene, base_dir):
        self.scene = scene
        e = scene["ego"]
        self.ego = np.array([e["x"], e["y"], e["heading"], e["vx"], e["vy"], e["ax"], e["ay"]])
        center = Point(e["x"] + REAR_TO_CENTER * math.cos(e["heading"]), e["y"] + REAR_TO_CENTER * math.sin(e["heading"]))
        near = lambda poly: poly.distance(center) <= 100.0
        m = scene["map"]
        route = set(scene["route"]["roadblocks"])
        self.drivable = [Polygon(r["polygon"]) for r in m["roadblocks"] if not r["connector"]]
        self.drivable += [Polygon(a["polygon"]) for a in m["intersections"] + m.get("carparks", []) + m.get("drivable_areas", [])]
        self.drivable = [p for p in self.drivable if near(p)]
        self.intersections = [p for p in (Polygon(a["polygon"]) for a in m["intersections"]) if near(p)]
        self.lanes = [(Polygon(l["polygon"]), l["roadblock"] in route) for l in m["lanes"] if near(Polygon(l["polygon"]))]
        self.centerline = LineString([(p[0], p[1]) for p in scene["route"]["centerline"]])
        # ego polygon at t = 0, for dropping overlapping objects
        ego_poly = Polygon(box_corners(center.x, center.y, e["heading"], HALF_LENGTH, HALF_WIDTH))
        self.objects = []  # (type, stopped, [polygon or None] * 41)
        for o in scene["objects"]:
            st = o["states"]
            polys, first_speed = [], None
            for i in range(N_STATES):
                t = i * DT
                if len(st) == 1:
                    s = st[0]
                    x, y, h, vx, vy = s["x"], s["y"], s["heading"], s["vx"], s["vy"]
                else:
                    if t < st[0]["t"] - 1e-9 or t > st[-1]["t"] + 1e-9:
                        polys.append(None)
                        continue
                    k = 0
                    while k + 2 < len(st) and st[k + 1]["t"] < t - 1e-9:
                        k += 1
                    a, b = st[k], st[k + 1]
                    f = min(max((t - a["t"]) / (b["t"] - a["t"]), 0.0), 1.0)
                    x = a["x"] + f * (b["x"] - a["x"])
                    y = a["y"] + f * (b["y"] - a["y"])
                    h = a["heading"] + f * normalize(b["heading"] - a["heading"])
                    vx = a["vx"] + f * (b["vx"] - a["vx"])
                    vy = a["vy"] + f * (b["vy"] - a["vy"])
                if first_speed is None:
                    first_speed = math.hypot(vx, vy)
                polys.append(Polygon(box_corners(x, y, h, o["length"] / 2, o["width"] / 2)))
            if first_speed is None:
                continue
            if polys[0] is not None and polys[0].intersects(ego_poly):
                continue
            agent = o["type"] != "static"
            self.objects.append((agent, (not agent) or first_speed <= 0.05, polys))
        lane_by_id = {l["id"]: l for l in m["lanes"]}
        self.red = [[] for _ in range(N_STATES)]
        for light in scene["traffic_lights"]:
            lane = lane_by_id[light["lane"]]
            if lane["roadblock"] not in route:
                continue
            poly = Polygon(lane["polygon"])
            for i in range(N_STATES):
                state = "unknown"
                for entry in light["states"]:
                    if entry["t"] <= i * DT + 1e-9:
                        state = entry["state"]
                if state == "red":
                    self.red[i].append(poly)
        # history for HC: arange(start, end, 0.1 s) in microseconds, last dropped
        hist = scene["history"]
        self.history = None
        if len(hist) >= 2:
            start, end = round(hist[0]["t"] * 1e6), round(hist[-1]["t"] * 1e6)
            times = np.arange(start, end, 100000, dtype=np.int64)[:-1]
            rows = []
            for tu in times:
                t = tu * 1e-6
                k = 0
                while k + 2 < len(hist) and hist[k + 1]["t"] < t:
                    k += 1
                a, b = hist[k], hist[k + 1]
                f = min(max((t - a["t"]) / (b["t"] - a["t"]), 0.0), 1.0)
                row = np.zeros(11)
                row[0] = a["x"] + f * (b["x"] - a["x"])
                row[1] = a["y"] + f * (b["y"] - a["y"])
                row[2] = a["heading"] + f * normalize(b["heading"] - a["heading"])
                row[5] = a["ax"] + f * (b["ax"] - a["ax"])
                row[6] = a["ay"] + f * (b["ay"] - a["ay"])
                rows.append(row)
            self.history = np.array(rows)


def box_corners(cx, cy, h, hl, hw):
    """Ring [front-left, rear-left, rear-right, front-right] (translate_lon_and_lat)."""
    def t(lon, lat):
        return (cx + lat * math.cos(h + math.pi / 2) + lon * math.cos(h), cy + lat * math.sin(h + math.pi / 2) + lon * math.sin(h))
    return [t(hl, hw), t(-hl, hw), t(-hl, -hw), t(hl, -hw)]


# ---------------------------------------------------------------- scorer
def relative_angle(rear, heading, centroid):
    v = np.array([centroid.x - rear[0], centroid.y - rear[1]])
    dot = np.dot(np.array([math.cos(heading), math.sin(heading)]), v / np.linalg.norm(v))
    return float(np.arccos(np.clip(dot, -1.0, 1.0)))  # clamped: the documented deviation


def score_states(ctx, states, with_history=True):
    """Raw NAVSIM scores of one tracked trajectory (41, 11)."""
    h = states[:, 2]
    centers = np.stack([states[:, 0] + REAR_TO_CENTER * np.cos(h), states[:, 1] + REAR_TO_CENTER * np.sin(h)], axis=1)
    corners = [box_corners(centers[i, 0], centers[i, 1], h[i], HALF_LENGTH, HALF_WIDTH) for i in range(N_STATES)]
    polys = [Polygon(c) for c in corners]
    pts = np.array([[*c, (centers[i, 0], centers[i, 1])] for i, c in enumerate(corners)])  # (41, 5, 2)
    xs, ys = pts[..., 0].reshape(-1), pts[..., 1].reshape(-1)
    in_drv = np.array([contains(p, xs, ys) for p in ctx.drivable]).reshape(len(ctx.drivable), N_STATES, 5) if ctx.drivable else np.zeros((0, N_STATES, 5), bool)
    in_lane = np.array([contains(p, xs, ys) for p, _ in ctx.lanes]).reshape(len(ctx.lanes), N_STATES, 5) if ctx.lanes else np.zeros((0, N_STATES, 5), bool)
    on_route = np.array([r for _, r in ctx.lanes], dtype=bool)
    corner_lane = in_lane[:, :, :4]  # (lanes, 41, 4)
    multiple = ((corner_lane.sum(axis=-1) > 0).sum(axis=0) > 1) & np.all(corner_lane.sum(axis=-1) != 4, axis=0)
    nondrv = (corner_lane.shape[1] and ((in_drv[:, :, :4].sum(axis=0) > 0).sum(axis=-1) < 4))
    oncoming = in_lane[on_route][:, :, 4].sum(axis=0) == 0
    cx, cy = centers[:, 0], centers[:, 1]
    in_inter = np.array([contains(p, cx, cy) for p in ctx.intersections]).any(axis=0) if ctx.intersections else np.zeros(N_STATES, bool)
    speed = np.hypot(states[:, 3], states[:, 4])

    # NC
    nc = 1.0
    ignored = set()
    for t in range(N_STATES):
        for k, (agent, stopped, opolys) in enumerate(ctx.objects):
            op = opolys[t]
            if op is None or k in ignored or not polys[t].intersects(op):
                continue
            if speed[t] <= 0.05:
                fault = False
            elif stopped:
                fault = True
            elif relative_angle(states[t, :2], h[t], op.centroid) > np.deg2rad(150):
                fault = False
            elif LineString([corners[t][0], corners[t][3]]).intersects(op):
                fault = True
            else:
                fault = bool(multiple[t] or nondrv[t])
            if fault:
                nc = min(nc, 0.0 if agent else 0.5)
            else:
                ignored.add(k)
    dac = 0.0 if np.any(nondrv) else 1.0
    # DDC
    prog = np.zeros(N_STATES)
    prog[1:] = np.linalg.norm(centers[1:] - centers[:-1], axis=-1)
    prog[~oncoming | in_inter] = 0.0
    window = [prog[max(0, t - 10): t + 1].sum() for t in range(N_STATES)]
    worst = max(window)
    ddc = 1.0 if worst < 2.0 else (0.5 if worst < 6.0 else 0.0)
    # TLC
    tlc = 1.0
    for t in range(N_STATES):
        if any(polys[t].intersects(rp) for rp in ctx.red[t]):
            tlc = 0.0
            break
    # progress
    progress = max(0.0, ctx.centerline.project(Point(centers[-1])) - ctx.centerline.project(Point(centers[0])))
    # TTC
    ttc = 1.0
    ignored = set()
    for t in range(32):
        for f in (0, 3, 6, 9):
            step = t + f
            d = f * DT
            moved = Polygon([(x + math.cos(h[t]) * speed[t] * d, y + math.sin(h[t]) * speed[t] * d) for x, y in corners[t]])
            for k, (agent, stopped, opolys) in enumerate(ctx.objects):
                op = opolys[step]
                if op is None or k in ignored or speed[t] < 5e-3 or not moved.intersects(op):
                    continue
                ang = relative_angle(states[t, :2], h[t], op.centroid)
                rear_in_inter = any(p.contains(Point(states[t, 0], states[t, 1])) for p in ctx.intersections)
                if ang < np.deg2rad(30) or ((multiple[t] or nondrv[t] or rear_in_inter) and not ang > np.deg2rad(150)):
                    ttc = 0.0
                else:
                    ignored.add(k)
    # LK
    lk = 1.0
    count = 0
    for t in range(N_STATES):
        if in_inter[t]:
            continue
        if Point(centers[t]).distance(ctx.centerline) > 0.5:
            count += 1
        else:
            count = 0
        if count >= 20:
            lk = 0.0
            break
    hc = history_comfort(ctx.history, states) if with_history else 1.0
    return {"nc": nc, "dac": dac, "ddc": ddc, "tlc": tlc, "progress": progress, "ttc": ttc, "lk": lk, "hc": hc}


def sg(x, window, order, deriv=0):
    w = min(window, len(x))
    if deriv:
        return np.round(savgol_filter(x, polyorder=order, window_length=w, deriv=deriv, delta=DT), 8)
    return np.round(savgol_filter(x, polyorder=order, window_length=w), 8)


def unwrap(hd):
    adj = np.zeros_like(hd)
    adj[1:] = np.cumsum(np.round(np.diff(hd) / (2 * np.pi)))
    return hd - 2 * np.pi * adj


def history_comfort(history, states):
    if history is None:
        return 1.0
    s = np.concatenate([history, states], axis=0)
    lon = s[:, 5] + REAR_TO_CENTER * (s[:, 9] ** 2 + s[:, 10])
    lat = s[:, 6]
    mag = np.hypot(s[:, 5], s[:, 6])
    lon_f = sg(lon, 8, 2)
    ok = np.all((lon_f > -4.05) & (lon_f < 2.40))
    ok &= np.all(np.abs(sg(lat, 8, 2)) < 4.89)
    ok &= np.all(np.abs(sg(sg(mag, 8, 2), 15, 2, 1)) < 8.37)
    ok &= np.all(np.abs(sg(lon_f, 15, 2, 1)) < 4.13)
    hu = unwrap(s[:, 2])
    ok &= np.all(np.abs(sg(hu, 5, 3, 2)) < 1.93)
    ok &= np.all(np.abs(sg(hu, 5, 2, 1)) < 0.95)
    return 1.0 if ok else 0.0


def ec_features(s):
    acc = sg(np.hypot(s[:, 5], s[:, 6]), 8, 2)
    hu = unwrap(s[:, 2])
    return acc, sg(acc, 15, 2, 1), sg(hu, 5, 2, 1), sg(hu, 5, 2, 2)


def extended_comfort(cur, prev, o=5):
    a = ec_features(cur[:-o])
    b = ec_features(prev[o:])
    rms = [math.sqrt(np.mean((x - y) ** 2)) for x, y in zip(a, b)]
    return 1.0 if rms[0] <= 0.7 and rms[1] <= 0.5 and rms[2] <= 0.1 and rms[3] <= 0.1 else 0.0


def load(path):
    with open(path) as f:
        scene = json.load(f)
    base = os.path.dirname(os.path.abspath(path))
    c = scene["candidates"]
    poses = np.load(os.path.join(base, c["npy"])).astype(np.float64) if "npy" in c else np.array(c["poses"], dtype=np.float64)
    return scene, base, poses, c["interval"]


def epdms(m):
    weighted = 5 * m["ep"] + 5 * m["ttc"] + 2 * m["lk"] + 2 * m["hc"]
    total = 14.0
    if m.get("ec") is not None:
        weighted += 2 * m["ec"]
        total = 16.0
    return m["nc"] * m["dac"] * m["ddc"] * m["tlc"] * weighted / total


def mult(r):
    return r["nc"] * r["dac"] * r["ddc"] * r["tlc"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene")
    ap.add_argument("--prev")
    ap.add_argument("--every", type=int, default=1)
    args = ap.parse_args()
    scene, base, poses, interval = load(args.scene)
    ctx = Context(scene, base)
    ego_pose = ctx.ego[:3]
    def tracked(c, traj, interval):
        return track(c.ego, interpolate(c.ego[:3], traj, interval))
    pdm = scene["pdm_closed"]
    ref = score_states(ctx, tracked(ctx, pdm["poses"], pdm["interval"]))
    human = None
    if scene["kind"] == "original":
        hm = scene["human"]
        human = score_states(ctx, tracked(ctx, hm["poses"], hm["interval"]), with_history=False)
        d = human["progress"] * mult(human)
        human["ep"] = min(max(human["progress"] / d, 0.0), 1.0) if d > 5.0 else 1.0
    prev = None
    if args.prev:
        pscene, pbase, ppose, pinterval = load(args.prev)
        pctx = Context(pscene, pbase)
    indices = list(range(0, len(poses), args.every))
    out = []
    for i in indices:
        st = tracked(ctx, poses[i], interval)
        r = score_states(ctx, st)
        d = max(ref["progress"] * mult(ref), r["progress"] * mult(r))
        r["ep"] = min(max(r["progress"] / d, 0.0), 1.0) if d > 5.0 else 1.0
        r["ec"] = extended_comfort(st, tracked(pctx, ppose[i], pinterval)) if args.prev else None
        if human is not None:
            for k in ["nc", "dac", "ddc", "tlc", "ep", "ttc", "lk", "hc"]:
                if human[k] == 0:
                    r[k] = 1.0
        r["epdms"] = epdms(r)
        del r["progress"]
        out.append(r)
    print(json.dumps({"token": scene["token"], "indices": indices, "candidates": out}))


if __name__ == "__main__":
    main()
