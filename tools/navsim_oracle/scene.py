"""Reading and checking `epdms-scene/1` files (docs/scene-format.md) for the
NAVSIM oracle. Pure data handling: nothing here scores anything.

Every error names the file and the field path, e.g.
``scene.json: objects[3].states[2].t: times must increase``.
"""
import json
import math
import os

import numpy as np

GRID = 0.5  # NAVSIM's metric cache samples objects and lights at 2 Hz
GRID_TOL = 1e-6


class SceneError(ValueError):
    pass


class _Checker:
    def __init__(self, path):
        self.path = path
        self.name = os.path.basename(path)

    def fail(self, field, msg):
        raise SceneError(f"{self.path}: {field}: {msg}")

    def obj(self, v, field):
        if not isinstance(v, dict):
            self.fail(field, "must be an object")
        return v

    def arr(self, v, field, min_len=0):
        if not isinstance(v, list):
            self.fail(field, "must be an array")
        if len(v) < min_len:
            self.fail(field, f"needs at least {min_len} entries")
        return v

    def num(self, d, key, field, optional=False, default=None):
        if key not in d or d[key] is None:
            if optional:
                return default
            self.fail(f"{field}.{key}" if field else key, "missing")
        v = d[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(f"{field}.{key}" if field else key, "must be a finite number")
        return float(v)

    def string(self, d, key, field):
        if key not in d:
            self.fail(f"{field}.{key}" if field else key, "missing")
        if not isinstance(d[key], str) or not d[key]:
            self.fail(f"{field}.{key}" if field else key, "must be a non-empty string")
        return d[key]

    def ring(self, v, field):
        self.arr(v, field, 3)
        out = []
        for k, p in enumerate(v):
            if not isinstance(p, list) or len(p) < 2 or not all(
                isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in p[:2]
            ):
                self.fail(f"{field}[{k}]", "must be [x, y] with finite numbers")
            out.append((float(p[0]), float(p[1])))
        return out

    def on_grid(self, t, field):
        k = round(t / GRID)
        if abs(t - k * GRID) > GRID_TOL:
            self.fail(
                field,
                f"time {t!r} is not on the 0.5 s grid: NAVSIM's metric cache samples objects and lights at "
                "2 Hz (metric_cache_processor), so knots between grid points cannot be expressed",
            )
        return k * GRID


def _trajectory(c, d, field, base):
    c.obj(d, field)
    interval = c.num(d, "interval", field)
    if interval <= 0:
        c.fail(f"{field}.interval", "must be > 0")
    if "npy" in d and d["npy"] is not None:
        if not isinstance(d["npy"], str):
            c.fail(f"{field}.npy", "must be a path")
        p = os.path.join(base, d["npy"])
        try:
            poses = np.load(p)
        except Exception as e:  # noqa: BLE001
            c.fail(f"{field}.npy", f"cannot read {p}: {e}")
        if poses.dtype not in (np.float32, np.float64):
            c.fail(f"{field}.npy", f"{p}: dtype {poses.dtype}, expected float32 or float64")
    elif "poses" in d:
        try:
            poses = np.array(d["poses"], dtype=np.float64)
        except (ValueError, TypeError):
            c.fail(f"{field}.poses", "must be a numeric array")
    else:
        c.fail(field, "needs `poses` or `npy`")
    return interval, poses


def _horizon(c, interval, n_poses, field):
    if abs(n_poses * interval - 4.0) > 1e-6:
        c.fail(field, f"{n_poses} poses x {interval} s = {n_poses * interval} s, must cover 4.0 s")


def load_scene(path, need_human):
    """Returns a dict with the checked, typed contents of one scene file."""
    c = _Checker(path)
    try:
        with open(path) as f:
            s = json.load(f)
    except OSError as e:
        raise SceneError(f"{path}: cannot read: {e}")
    except json.JSONDecodeError as e:
        raise SceneError(f"{path}: not valid JSON: {e}")
    c.obj(s, "(top level)")
    base = os.path.dirname(os.path.abspath(path))
    if s.get("format") != "epdms-scene/1":
        c.fail("format", f"must be \"epdms-scene/1\", got {s.get('format')!r}")
    token = c.string(s, "token", "")
    kind = s.get("kind")
    if kind not in ("original", "synthetic"):
        c.fail("kind", "must be \"original\" or \"synthetic\"")
    if "dt" in s and abs(c.num(s, "dt", "") - 0.1) > 1e-12:
        c.fail("dt", "must be 0.1")
    if "horizon_steps" in s and s["horizon_steps"] != 40:
        c.fail("horizon_steps", "must be 40")

    e = c.obj(s.get("ego"), "ego")
    ego = {k: c.num(e, k, "ego", optional=k in ("vy", "ax", "ay", "steering_angle"), default=0.0)
           for k in ("x", "y", "heading", "vx", "vy", "ax", "ay", "steering_angle")}
    veh = e.get("vehicle")
    if veh is None:
        ego["vehicle"] = None
    else:
        c.obj(veh, "ego.vehicle")
        ego["vehicle"] = {k: c.num(veh, k, "ego.vehicle") for k in ("width", "front_length", "rear_length", "wheel_base")}
        for k, v in ego["vehicle"].items():
            if v <= 0:
                c.fail(f"ego.vehicle.{k}", "must be > 0")

    history = []
    prev_t = None
    for i, h in enumerate(c.arr(s.get("history", []), "history")):
        f = f"history[{i}]"
        c.obj(h, f)
        st = {k: c.num(h, k, f, optional=k in ("vx", "vy", "ax", "ay"), default=0.0)
              for k in ("t", "x", "y", "heading", "vx", "vy", "ax", "ay")}
        if prev_t is not None and st["t"] <= prev_t:
            c.fail(f"{f}.t", "times must increase")
        prev_t = st["t"]
        history.append(st)
    if history and abs(history[-1]["t"]) > 1e-9:
        c.fail(f"history[{len(history) - 1}].t", "history must end at t = 0")

    m = c.obj(s.get("map"), "map")
    lanes, roadblocks = [], []
    ids = {}
    for i, r in enumerate(c.arr(m.get("roadblocks", []), "map.roadblocks")):
        f = f"map.roadblocks[{i}]"
        c.obj(r, f)
        rid = c.string(r, "id", f)
        if rid in ids:
            c.fail(f"{f}.id", f"duplicate roadblock id {rid!r}")
        if not isinstance(r.get("connector", False), bool):
            c.fail(f"{f}.connector", "must be true or false")
        ids[rid] = len(roadblocks)
        roadblocks.append({"id": rid, "connector": bool(r.get("connector", False)),
                           "polygon": c.ring(r.get("polygon"), f"{f}.polygon"), "lanes": []})
    lane_ids = {}
    for i, l in enumerate(c.arr(m.get("lanes", []), "map.lanes")):
        f = f"map.lanes[{i}]"
        c.obj(l, f)
        lid = c.string(l, "id", f)
        if lid in lane_ids:
            c.fail(f"{f}.id", f"duplicate lane id {lid!r}")
        rb = c.string(l, "roadblock", f)
        if rb not in ids:
            c.fail(f"{f}.roadblock", f"unknown roadblock {rb!r}")
        conn = l.get("connector", False)
        if not isinstance(conn, bool):
            c.fail(f"{f}.connector", "must be true or false")
        if conn != roadblocks[ids[rb]]["connector"]:
            c.fail(f"{f}.connector", f"lane connector flag {conn} differs from its roadblock {rb!r}'s")
        lane = {"id": lid, "roadblock": rb, "connector": conn, "polygon": c.ring(l.get("polygon"), f"{f}.polygon")}
        lane_ids[lid] = len(lanes)
        lanes.append(lane)
        roadblocks[ids[rb]]["lanes"].append(lane)

    def areas(key):
        out = []
        for i, a in enumerate(c.arr(m.get(key, []) or [], f"map.{key}")):
            f = f"map.{key}[{i}]"
            c.obj(a, f)
            out.append({"id": c.string(a, "id", f), "polygon": c.ring(a.get("polygon"), f"{f}.polygon")})
        return out

    intersections, carparks, drivable_areas = areas("intersections"), areas("carparks"), areas("drivable_areas")

    r = c.obj(s.get("route"), "route")
    route_ids = []
    for i, rid in enumerate(c.arr(r.get("roadblocks"), "route.roadblocks", 1)):
        if not isinstance(rid, str) or rid not in ids:
            c.fail(f"route.roadblocks[{i}]", f"unknown roadblock {rid!r}")
        route_ids.append(rid)
    if r.get("centerline") is None:
        c.fail("route.centerline", "missing (the oracle needs the PDM-Closed centerline; it does not plan)")
    centerline = []
    for i, p in enumerate(c.arr(r["centerline"], "route.centerline", 2)):
        if not isinstance(p, list) or len(p) != 3 or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in p
        ):
            c.fail(f"route.centerline[{i}]", "must be [x, y, heading] with finite numbers")
        centerline.append(tuple(float(v) for v in p))

    objects, seen = [], set()
    for i, o in enumerate(c.arr(s.get("objects", []), "objects")):
        f = f"objects[{i}]"
        c.obj(o, f)
        oid = c.string(o, "id", f)
        if oid in seen:
            c.fail(f"{f}.id", f"duplicate object id {oid!r}")
        seen.add(oid)
        typ = o.get("type")
        if typ not in ("vehicle", "pedestrian", "bicycle", "static"):
            c.fail(f"{f}.type", "must be vehicle, pedestrian, bicycle or static")
        length, width = c.num(o, "length", f), c.num(o, "width", f)
        if length <= 0 or width <= 0:
            c.fail(f, "length and width must be > 0")
        states, prev_t = [], None
        for j, st in enumerate(c.arr(o.get("states"), f"{f}.states", 1)):
            g = f"{f}.states[{j}]"
            c.obj(st, g)
            agent = typ != "static"
            d = {k: c.num(st, k, g, optional=(k in ("vx", "vy") and not agent), default=0.0)
                 for k in ("t", "x", "y", "heading", "vx", "vy")}
            if prev_t is not None and d["t"] <= prev_t:
                c.fail(f"{g}.t", "times must increase")
            prev_t = d["t"]
            c.on_grid(d["t"], f"{g}.t")
            states.append(d)
        objects.append({"id": oid, "type": typ, "length": length, "width": width, "states": states})

    lights = []
    for i, tl in enumerate(c.arr(s.get("traffic_lights", []), "traffic_lights")):
        f = f"traffic_lights[{i}]"
        c.obj(tl, f)
        lane = c.string(tl, "lane", f)
        if lane not in lane_ids:
            c.fail(f"{f}.lane", f"unknown lane {lane!r}")
        entries, prev_t = [], None
        for j, en in enumerate(c.arr(tl.get("states"), f"{f}.states", 1)):
            g = f"{f}.states[{j}]"
            c.obj(en, g)
            t = c.num(en, "t", g)
            if prev_t is not None and t <= prev_t:
                c.fail(f"{g}.t", "times must increase")
            prev_t = t
            c.on_grid(t, f"{g}.t")
            if en.get("state") not in ("red", "yellow", "green", "unknown"):
                c.fail(f"{g}.state", "must be red, yellow, green or unknown")
            entries.append((t, en["state"]))
        lights.append({"lane": lane, "states": entries})

    cand = c.obj(s.get("candidates"), "candidates")
    interval, poses = _trajectory(c, cand, "candidates", base)
    if poses.ndim != 3 or poses.shape[2] != 3 or poses.shape[0] < 1:
        c.fail("candidates", f"shape {poses.shape}, expected (N, P, 3)")
    _horizon(c, interval, poses.shape[1], "candidates")
    if not np.all(np.isfinite(poses)):
        bad = np.argwhere(~np.isfinite(poses))[0]
        c.fail(f"candidates.poses[{bad[0]}][{bad[1]}]", "not finite")

    def single(key, required):
        d = s.get(key)
        if d is None:
            if required:
                c.fail(key, "missing")
            return None
        iv, p = _trajectory(c, d, key, base)
        if p.ndim != 2 or p.shape[1] != 3:
            c.fail(key, f"shape {p.shape}, expected (P, 3)")
        _horizon(c, iv, p.shape[0], key)
        if not np.all(np.isfinite(p)):
            c.fail(f"{key}.poses", "not finite")
        return {"interval": iv, "poses": p}

    human = single("human", need_human and kind == "original")
    pdm_closed = single("pdm_closed", True)

    return {
        "path": path, "token": token, "kind": kind, "ego": ego, "history": history,
        "roadblocks": roadblocks, "lanes": lanes, "intersections": intersections, "carparks": carparks,
        "drivable_areas": drivable_areas, "route_roadblocks": route_ids, "centerline": centerline,
        "objects": objects, "traffic_lights": lights,
        "candidates": {"interval": interval, "poses": poses, "npy": "npy" in cand and cand["npy"] is not None},
        "human": human, "pdm_closed": pdm_closed,
    }
