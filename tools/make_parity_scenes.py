#!/usr/bin/python3
"""Writes small hand-built `epdms-scene/1` scenes for the NAVSIM parity
fixtures into tests/fixtures/parity/hand/, each aimed at one or more
sub-metrics (the scene's "note" field says which):

  collisions        static cone (no vx/vy) in the lane, a pedestrian
                    crossing the next lane, a faster car closing from behind
                    (NC 0 / 0.5 / not-at-fault rear hits, TTC)
  standstill        ego stopped, most candidates all zeros, a car rear-ends
                    the stopped ego (not at fault), P-controller branch
  offroad           a car park on one side, kerb on the other (DAC, lanes)
  oncoming          candidates drifting into the opposite lanes (DDC)
  red_light         red route connector ahead, red off-route connector,
                    red left-turn connector of the route junction (TLC)
  human_runs_red    the logged human runs the red light (human filter)
  slow_progress     candidates at many speeds against PDM-Closed (EP)
  ref_fails         PDM-Closed reference hits a parked car (EP when the
                    reference fails a multiplicative metric)
  ttc               slower lead car, car in the next lane (TTC)
  lane_keeping      lateral offsets held for 1-4 s, partly in a junction (LK)
  history_comfort   jerky logged history (HC), with a prev scene (EC)
  synthetic         `kind: synthetic`, no human, perturbed start, with prev
  big_vehicle       ego.vehicle a long, wide van instead of the Pacifica

Candidates: hand-made plans (constant accelerations, lane changes, curves,
stops) plus a strided subset of data/vocab/gtrs_8192.npy, stored next to
each scene as CANDIDATES.npy (float64, (N, 40, 3), 0.1 s). Deterministic.

    /usr/bin/python3 tools/make_parity_scenes.py
"""
import json
import math
import os

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "tests", "fixtures", "parity", "hand")
VOCAB = os.path.join(ROOT, "data", "vocab", "gtrs_8192.npy")
LANE_W = 3.5
PACIFICA = {"width": 2.297, "front_length": 4.049, "rear_length": 1.127, "wheel_base": 3.089}


# ------------------------------------------------------------------ map
def rect(x0, x1, y0, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def build_map(junction_x=None, carpark=None, extra_lanes=()):
    """A straight east-west road, two lanes each way (eastbound y in [-7, 0],
    westbound y in [0, 7]), from x = -100 to 300, optionally broken by a
    junction of length 20 m at junction_x with straight and left-turn
    connectors, and a car park."""
    lanes, roadblocks, intersections, carparks = [], [], [], []

    def road(rid, x0, x1, eastbound):
        ys = [(-7.0, -3.5), (-3.5, 0.0)] if eastbound else [(0.0, 3.5), (3.5, 7.0)]
        order = [1, 0] if eastbound else [0, 1]  # lane 0 is the inner lane, next to the centre line
        roadblocks.append({"id": rid, "connector": False, "polygon": rect(x0, x1, ys[0][0], ys[1][1])})
        for k, idx in enumerate(order):
            y0, y1 = ys[idx]
            yc = 0.5 * (y0 + y1)
            cl = [[x0, yc], [x1, yc]] if eastbound else [[x1, yc], [x0, yc]]
            lanes.append({"id": f"{rid}_{k}", "roadblock": rid, "connector": False,
                          "polygon": rect(x0, x1, y0, y1), "centerline": cl, "speed_limit": 13.89,
                          "successors": []})

    if junction_x is None:
        road("E1", -100.0, 300.0, True)
        road("W1", -100.0, 300.0, False)
    else:
        jx0, jx1 = junction_x, junction_x + 20.0
        road("E1", -100.0, jx0, True)
        road("E2", jx1, 300.0, True)
        road("W1", -100.0, jx0, False)
        road("W2", jx1, 300.0, False)
        # north-south road stubs so the junction is a junction
        roadblocks.append({"id": "N1", "connector": False, "polygon": rect(jx0, jx1, 10.0, 100.0)})
        lanes.append({"id": "N1_0", "roadblock": "N1", "connector": False, "polygon": rect(jx0 + 10, jx1, 10.0, 100.0),
                      "centerline": [[jx0 + 15, 10.0], [jx0 + 15, 100.0]], "speed_limit": 13.89, "successors": []})
        lanes.append({"id": "N1_1", "roadblock": "N1", "connector": False, "polygon": rect(jx0, jx0 + 10, 10.0, 100.0),
                      "centerline": [[jx0 + 5, 100.0], [jx0 + 5, 10.0]], "speed_limit": 13.89, "successors": []})
        intersections.append({"id": "J", "polygon": rect(jx0, jx1, -10.0, 10.0)})
        # eastbound straight connectors (route), westbound straight connectors
        roadblocks.append({"id": "CE", "connector": True, "polygon": rect(jx0, jx1, -7.0, 0.0)})
        lanes.append({"id": "CE_0", "roadblock": "CE", "connector": True, "polygon": rect(jx0, jx1, -3.5, 0.0),
                      "centerline": [[jx0, -1.75], [jx1, -1.75]], "speed_limit": 13.89, "successors": []})
        lanes.append({"id": "CE_1", "roadblock": "CE", "connector": True, "polygon": rect(jx0, jx1, -7.0, -3.5),
                      "centerline": [[jx0, -5.25], [jx1, -5.25]], "speed_limit": 13.89, "successors": []})
        # left turn from the inner eastbound lane to the northbound lane: a
        # band around a quarter circle, part of the route's connector roadblock
        # "CL" (on route in red_light so that a straight plan clips it)
        c = (jx0, 10.0)
        inner, outer = [], []
        for i in range(9):
            a = -math.pi / 2 + (math.pi / 2) * i / 8
            inner.append([c[0] + 10.0 * math.cos(a), c[1] + 10.0 * math.sin(a)])
            outer.append([c[0] + 13.5 * math.cos(a), c[1] + 13.5 * math.sin(a)])
        poly = [[round(p[0], 6), round(p[1], 6)] for p in inner + outer[::-1]]
        # clip to the junction box in x (the band starts at x = jx0)
        roadblocks.append({"id": "CL", "connector": True, "polygon": poly})
        lanes.append({"id": "CL_0", "roadblock": "CL", "connector": True, "polygon": poly,
                      "centerline": [[round(c[0] + 11.75 * math.cos(-math.pi / 2 + math.pi / 2 * i / 8), 6),
                                      round(c[1] + 11.75 * math.sin(-math.pi / 2 + math.pi / 2 * i / 8), 6)]
                                     for i in range(9)], "speed_limit": 8.0, "successors": []})
        roadblocks.append({"id": "CW", "connector": True, "polygon": rect(jx0, jx1, 0.0, 7.0)})
        lanes.append({"id": "CW_0", "roadblock": "CW", "connector": True, "polygon": rect(jx0, jx1, 0.0, 3.5),
                      "centerline": [[jx1, 1.75], [jx0, 1.75]], "speed_limit": 13.89, "successors": []})
    if carpark is not None:
        carparks.append({"id": "P", "polygon": carpark})
    lanes.extend(extra_lanes)
    return {"lanes": lanes, "roadblocks": roadblocks, "intersections": intersections, "carparks": carparks,
            "drivable_areas": []}


def route(junction_x=None, left_turn=False, y=-1.75):
    rbs = ["E1"] if junction_x is None else (["E1", "CE", "CL", "E2"] if left_turn else ["E1", "CE", "E2"])
    cl = [[x, y, 0.0] for x in np.arange(-100.0, 300.01, 2.0).tolist()]
    return {"roadblocks": rbs, "centerline": cl}


# ------------------------------------------------------------------ plans
def plan(v0, a=0.0, lateral=0.0, t_lat=(0.0, 4.0), yaw_rate=0.0, dt=0.1, n=40, stop=True):
    """Ego-frame poses (n, 3) at dt: longitudinal constant acceleration a
    from v0 (no reversing when stop), a smooth (cosine) lateral shift of
    `lateral` metres between t_lat, or a constant yaw rate."""
    out = []
    x = y = h = 0.0
    v = v0
    for k in range(1, n + 1):
        t = k * dt
        v_prev = v
        v = v0 + a * t
        if stop:
            v = max(v, 0.0)
        ds = 0.5 * (v_prev + v) * dt
        if yaw_rate:
            h += yaw_rate * dt
            x += ds * math.cos(h - 0.5 * yaw_rate * dt)
            y += ds * math.sin(h - 0.5 * yaw_rate * dt)
            out.append([x, y, h])
            continue
        x += ds
        t0, t1 = t_lat
        if lateral and t > t0:
            f = min(1.0, (t - t0) / (t1 - t0))
            yl = lateral * 0.5 * (1 - math.cos(math.pi * f))
            dyl = lateral * 0.5 * math.pi / (t1 - t0) * math.sin(math.pi * f) if f < 1.0 else 0.0
            hh = math.atan2(dyl, max(v, 1e-3)) if f < 1.0 else 0.0
        else:
            yl, hh = 0.0, 0.0
        out.append([x, yl, hh])
    return out


def coarse(p):
    """A 0.1 s plan (40 poses) as 8 poses at 0.5 s."""
    return [p[k] for k in range(4, 40, 5)]


def hand_candidates(v0, extra=()):
    c = []
    for a in (-4.0, -2.5, -1.5, -0.75, 0.0, 0.75, 1.5, 2.5):
        c.append(plan(v0, a))
    for lat in (-7.0, -3.5, -1.5, -0.8, 0.8, 1.5, 3.5, 7.0):
        c.append(plan(v0, 0.0, lat, (0.5, 3.0)))
    for lat in (-3.5, 3.5):
        c.append(plan(v0, -1.5, lat, (0.0, 2.0)))
    for w in (-0.4, -0.15, 0.15, 0.4):
        c.append(plan(v0, 0.0, yaw_rate=w))
    c.extend(extra)
    return c


def vocab_subset(stride, offset=0):
    v = np.load(VOCAB).astype(np.float64)
    return v[offset::stride]


# ------------------------------------------------------------------ objects
def obj_track(oid, typ, x0, y0, vx, vy, length=4.6, width=1.85, heading=None, t_end=4.0, t_start=0.0,
              ax=0.0, static_no_velocity=False):
    h = math.atan2(vy, vx) if heading is None else heading
    states = []
    t = t_start
    while t <= t_end + 1e-9:
        tt = t - t_start
        vxx = vx + ax * math.cos(h) * tt
        vyy = vy + ax * math.sin(h) * tt
        x = x0 + vx * tt + 0.5 * ax * math.cos(h) * tt * tt
        y = y0 + vy * tt + 0.5 * ax * math.sin(h) * tt * tt
        s = {"t": round(t, 6), "x": x, "y": y, "heading": h}
        if not static_no_velocity:
            s["vx"], s["vy"] = vxx, vyy
        states.append(s)
        t += 0.5
    return {"id": oid, "type": typ, "length": length, "width": width, "states": states}


def static(oid, x, y, heading=0.0, length=0.5, width=0.5, no_velocity=True):
    s = {"t": 0.0, "x": x, "y": y, "heading": heading}
    if not no_velocity:
        s["vx"], s["vy"] = 0.0, 0.0
    return {"id": oid, "type": "static", "length": length, "width": width, "states": [s]}


def history(v, a=0.0, jerky=None, x_now=0.0, y=-1.75):
    """Four 2 Hz states, t = -1.5 ... 0, ending at (x_now, y)."""
    out = []
    for k, t in enumerate((-1.5, -1.0, -0.5, 0.0)):
        vt = v + a * t
        x = x_now + v * t + 0.5 * a * t * t
        ax = a if jerky is None else jerky[k]
        out.append({"t": t, "x": x, "y": y, "heading": 0.0, "vx": vt, "vy": 0.0, "ax": ax, "ay": 0.0})
    return out


def scene(token, note, ego, objects, lights, mp, rt, cands, pdm, human, hist, kind="original", vehicle=None):
    e = {"x": ego[0], "y": ego[1], "heading": ego[2], "vx": ego[3], "vy": 0.0, "ax": ego[4] if len(ego) > 4 else 0.0,
         "ay": 0.0, "steering_angle": 0.0, "vehicle": vehicle or PACIFICA}
    return {
        "format": "epdms-scene/1", "token": token, "kind": kind, "note": note, "dt": 0.1, "horizon_steps": 40,
        "ego": e, "history": hist, "map": mp, "route": rt, "objects": objects, "traffic_lights": lights,
        "candidates": {"interval": 0.1, "npy": f"{token}_candidates.npy"},
        "human": None if human is None else {"interval": 0.5, "poses": coarse(human)},
        "pdm_closed": {"interval": 0.5, "poses": coarse(pdm)},
    }


def write(name, sc, cands):
    arr = np.asarray(cands, dtype=np.float64)
    assert arr.ndim == 3 and arr.shape[1:] == (40, 3), arr.shape
    np.save(os.path.join(OUT, sc["candidates"]["npy"]), arr)
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(sc, f, indent=None, separators=(",", ":"))
        f.write("\n")
    return arr.shape[0]


def main():
    os.makedirs(OUT, exist_ok=True)
    counts = {}
    lights_none = []  # noqa: F841 (a scene without lights)

    # ---- collisions: cone in lane, pedestrian crossing the next lane, car from behind
    v = 10.0
    mp = build_map()
    objs = [
        static("cone1", 38.0, -1.75),                      # static without vx / vy
        obj_track("ped1", "pedestrian", 24.0, -10.0, 0.0, 1.6, length=0.6, width=0.6),
        obj_track("car_behind", "vehicle", -25.0, -1.75, 12.0, 0.0),
        obj_track("car_ahead_next", "vehicle", 45.0, -5.25, 6.0, 0.0),
        obj_track("parked", "vehicle", 60.0, -8.5, 0.0, 0.0, heading=0.0),   # parked on the kerb
    ]
    human = plan(v, -1.2)  # stops short of the cone, ahead of the car behind
    pdm = plan(v, -2.4)
    cands = hand_candidates(v, [plan(v, -3.0, 3.5, (0.0, 1.5)), plan(v, 1.0, 3.5, (0.0, 1.5)),
                                plan(v, -6.0), plan(v, -1.0, 3.5, (1.0, 2.5))])
    cands = np.concatenate([np.asarray(cands), vocab_subset(128)], axis=0)
    sc = scene("hand_collisions", "NC (static 0.5, pedestrian 0, rear hits not at fault), TTC", (0.0, -1.75, 0.0, v),
               objs, lights_none, mp, route(), cands, pdm, human, history(v))
    counts["collisions"] = write("collisions", sc, cands)

    # ---- standstill: ego stopped, zero candidates, rear-ended
    mp = build_map()
    objs = [obj_track("rear_ender", "vehicle", -22.0, -1.75, 6.0, 0.0),
            obj_track("lead_stopped", "vehicle", 9.0, -1.75, 0.0, 0.0)]
    zeros = [[[0.0, 0.0, 0.0]] * 40 for _ in range(6)]
    creep = [plan(0.0, a) for a in (0.05, 0.1, 0.3, 1.0)] + [plan(0.0, 0.5, 1.0, (0.0, 4.0))]
    cands = np.concatenate([np.asarray(zeros + creep), vocab_subset(256, 3)], axis=0)
    sc = scene("hand_standstill", "ego stopped, all-zero candidates, rear-ended while stopped (not at fault)",
               (0.0, -1.75, 0.0, 0.0), objs, lights_none, mp, route(), cands, zeros[0], zeros[0], history(0.0))
    counts["standstill"] = write("standstill", sc, cands)

    # ---- offroad: car park on the right (south) between x = 15 and 45
    v = 8.0
    mp = build_map(carpark=rect(15.0, 45.0, -30.0, -7.0))
    objs = [obj_track("car_far", "vehicle", 80.0, 1.75, -8.0, 0.0, heading=math.pi)]
    extra = [plan(v, -1.0, yaw_rate=-0.3), plan(v, -2.0, -9.0, (1.0, 3.5)), plan(v, 0.0, -6.0, (0.0, 2.0)),
             plan(v, 0.0, -9.0, (0.0, 1.5)), plan(v, 0.0, 10.0, (0.5, 3.0)), plan(v, 0.0, 13.0, (0.5, 3.0))]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 1)], axis=0)
    sc = scene("hand_offroad", "DAC: a car park on one side, the kerb on the other; multiple lanes",
               (0.0, -1.75, 0.0, v), objs, lights_none, mp, route(), cands, plan(v), plan(v), history(v))
    counts["offroad"] = write("offroad", sc, cands)

    # ---- oncoming: drift into the westbound lanes
    v = 10.0
    mp = build_map()
    objs = [obj_track("onc1", "vehicle", 120.0, 5.25, -10.0, 0.0, heading=math.pi)]
    extra = [plan(v, 0.0, 3.5, (0.0, 1.0)), plan(v, 0.0, 5.0, (0.0, 1.0)), plan(v, 0.0, 5.0, (2.0, 3.0)),
             plan(v, 0.0, 5.0, (2.8, 3.8)), plan(v, -2.0, 5.0, (0.0, 1.5)), plan(v, 1.0, 8.0, (0.0, 2.0)),
             plan(v, 0.0, 3.0, (0.0, 1.0)), plan(v, 0.0, 2.6, (0.0, 1.0))]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 2)], axis=0)
    sc = scene("hand_oncoming", "DDC: candidates in the opposite lanes for 0-4 s", (0.0, -1.75, 0.0, v), objs,
               lights_none, mp, route(), cands, plan(v), plan(v), history(v))
    counts["oncoming"] = write("oncoming", sc, cands)

    # ---- red light at a junction 30 m ahead (x = 30 ... 50)
    v = 10.0
    jx = 30.0
    mp = build_map(junction_x=jx)
    lights = [
        {"lane": "CE_0", "states": [{"t": 0.0, "state": "green"}, {"t": 1.0, "state": "yellow"},
                                    {"t": 2.0, "state": "red"}]},
        {"lane": "CE_1", "states": [{"t": 0.0, "state": "red"}]},
        {"lane": "CW_0", "states": [{"t": 0.0, "state": "red"}]},          # off route: ignored
        {"lane": "CL_0", "states": [{"t": 0.0, "state": "red"}, {"t": 3.0, "state": "green"}]},
    ]
    objs = [obj_track("cross1", "vehicle", jx + 15.0, 60.0, 0.0, -1.0, heading=-math.pi / 2),
            obj_track("lead_far", "vehicle", 90.0, -1.75, 10.0, 0.0)]
    stop_at = lambda d: plan(v, -v * v / (2 * d))  # noqa: E731
    extra = [stop_at(d) for d in (18.0, 22.0, 25.0, 27.0, 29.0, 32.0, 36.0)] + [plan(v, 2.0), plan(v, -0.5)]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 5)], axis=0)
    sc = scene("hand_red_light", "TLC: red route connector, red off-route connector, red left-turn connector",
               (0.0, -1.75, 0.0, v), objs, lights, mp, route(jx, left_turn=True), cands, stop_at(24.0),
               stop_at(24.0), history(v))
    counts["red_light"] = write("red_light", sc, cands)

    # ---- the human runs the red light: human filter lifts TLC
    sc = scene("hand_human_runs_red", "human filter: the logged human runs the red light (TLC lifted to 1)",
               (0.0, -1.75, 0.0, v), objs, lights, mp, route(jx, left_turn=True), cands, stop_at(24.0),
               plan(v, 0.5), history(v))
    sc["candidates"]["npy"] = "hand_red_light_candidates.npy"
    with open(os.path.join(OUT, "human_runs_red.json"), "w") as f:
        json.dump(sc, f, separators=(",", ":"))
        f.write("\n")
    counts["human_runs_red"] = cands.shape[0]

    # ---- slow progress: many speeds against PDM-Closed
    v = 12.0
    mp = build_map()
    objs = [obj_track("lead", "vehicle", 70.0, -1.75, 12.0, 0.0)]
    extra = [plan(v, a) for a in (-3.0, -2.0, -1.0, -0.5, -0.25, 0.25, 0.5, 1.0)] + \
            [plan(s, 0.0) for s in (0.5, 1.0, 1.2, 1.3, 2.0, 4.0)] + [plan(v, -v / 4.0)]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 7)], axis=0)
    sc = scene("hand_slow_progress", "EP: progress ratios against PDM-Closed", (0.0, -1.75, 0.0, v), objs,
               lights_none, mp, route(), cands, plan(v), plan(v), history(v))
    counts["slow_progress"] = write("slow_progress", sc, cands)

    # ---- the reference fails: PDM-Closed runs into a parked car
    v = 8.0
    mp = build_map()
    objs = [obj_track("parked_in_lane", "vehicle", 30.0, -1.75, 0.0, 0.0, heading=0.0),
            static("barrier", 24.0, -5.25, length=2.0, width=0.4, no_velocity=False)]
    extra = [plan(v, -v * v / (2 * d)) for d in (18.0, 20.0, 22.0)] + [plan(v, 0.0, 3.5, (0.0, 2.0))]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 9)], axis=0)
    sc = scene("hand_ref_fails", "EP when the PDM-Closed reference fails NC (a parked car in the lane)",
               (0.0, -1.75, 0.0, v), objs, lights_none, mp, route(), cands, plan(v), plan(v, -v * v / 40.0),
               history(v))
    counts["ref_fails"] = write("ref_fails", sc, cands)

    # ---- TTC: slower lead car, car in the next lane
    v = 11.0
    mp = build_map()
    objs = [obj_track("lead_slow", "vehicle", 16.0, -1.75, 5.0, 0.0),
            obj_track("next_lane", "vehicle", 4.0, -5.25, 9.0, 0.0),
            obj_track("cyclist", "bicycle", 40.0, -6.2, 4.0, 0.0, length=1.8, width=0.7)]
    extra = [plan(v, a) for a in (-3.5, -3.0, -2.0, -1.0)] + [plan(v, -1.0, -3.5, (0.5, 2.5))]
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(128, 11)], axis=0)
    sc = scene("hand_ttc", "TTC: a slower lead car, a car and a cyclist in the next lane", (0.0, -1.75, 0.0, v),
               objs, lights_none, mp, route(), cands, plan(v, -2.5), plan(v, -2.5), history(v))
    counts["ttc"] = write("ttc", sc, cands)

    # ---- lane keeping: held offsets, a junction at x = 40 ... 60
    v = 9.0
    jx = 40.0
    mp = build_map(junction_x=jx)
    extra = []
    for lat in (0.45, 0.55, 0.7, 1.0, -0.7, -1.2):
        for t0, t1 in ((0.0, 0.5), (1.0, 1.5), (1.8, 2.2), (2.2, 2.6)):
            extra.append(plan(v, 0.0, lat, (t0, t1)))
    cands = np.concatenate([np.asarray(hand_candidates(v, extra)), vocab_subset(256, 13)], axis=0)
    sc = scene("hand_lane_keeping", "LK: offsets from the centreline held 1.4-4 s, partly inside a junction",
               (0.0, -1.75, 0.0, v), [], lights_none, mp, route(jx), cands, plan(v), plan(v), history(v))
    counts["lane_keeping"] = write("lane_keeping", sc, cands)

    # ---- history comfort (jerky history) + prev scene for EC
    v = 9.0
    mp = build_map()
    objs = [obj_track("lead", "vehicle", 40.0, -1.75, 9.0, 0.0)]
    hist_jerky = history(v, 0.0, jerky=[0.0, 0.0, 1.5, -1.5])
    cands_list = hand_candidates(v, [plan(v, a) for a in (-3.0, -1.0, 1.0, 2.0)])
    cands = np.concatenate([np.asarray(cands_list), vocab_subset(128, 15)], axis=0)
    sc = scene("hand_history_comfort", "HC: a jerky logged history; EC with the prev scene",
               (0.0, -1.75, 0.0, v, -1.5), objs, lights_none, mp, route(), cands, plan(v), plan(v), hist_jerky)
    counts["history_comfort"] = write("history_comfort", sc, cands)
    # prev: 0.5 s earlier the ego was 4.5 m back; the lead car too
    objs_prev = [obj_track("lead", "vehicle", 40.0 - 4.5, -1.75, 9.0, 0.0)]
    hist_prev = history(v, 0.0, jerky=[0.0, 0.0, 0.0, 1.5], x_now=-4.5)
    scp = scene("hand_history_comfort_prev", "prev frame (0.5 s earlier) of hand_history_comfort",
                (-4.5, -1.75, 0.0, v, 1.5), objs_prev, lights_none, mp, route(), cands, plan(v), plan(v), hist_prev)
    scp["candidates"]["npy"] = "hand_history_comfort_candidates.npy"
    with open(os.path.join(OUT, "history_comfort_prev.json"), "w") as f:
        json.dump(scp, f, separators=(",", ":"))
        f.write("\n")

    # ---- synthetic: perturbed start (0.6 m left, heading 0.05), no human, with prev
    v = 10.0
    jx = 50.0
    mp = build_map(junction_x=jx, carpark=rect(10.0, 40.0, -25.0, -7.0))
    lights = [{"lane": "CE_0", "states": [{"t": 0.0, "state": "green"}, {"t": 2.5, "state": "red"}]},
              {"lane": "CE_1", "states": [{"t": 0.0, "state": "green"}, {"t": 2.5, "state": "red"}]}]
    objs = [obj_track("lead", "vehicle", 22.0, -1.75, 8.0, 0.0), static("cone_s", 30.0, -6.5),
            obj_track("ped_s", "pedestrian", 47.0, -9.0, 0.0, 1.2, length=0.6, width=0.6)]
    cands = np.concatenate([np.asarray(hand_candidates(v, [plan(v, -2.0, -0.6, (0.0, 2.0))])),
                            vocab_subset(128, 17)], axis=0)
    sc = scene("hand_synthetic", "kind synthetic (no human, no filter), perturbed start, EC with prev",
               (0.0, -1.15, 0.05, v), objs, lights, mp, route(jx), cands, plan(v, -1.0, -0.6, (0.0, 2.0)), None,
               history(v, y=-1.15), kind="synthetic")
    counts["synthetic"] = write("synthetic", sc, cands)
    lights_p = [{"lane": "CE_0", "states": [{"t": 0.0, "state": "green"}, {"t": 3.0, "state": "red"}]},
                {"lane": "CE_1", "states": [{"t": 0.0, "state": "green"}, {"t": 3.0, "state": "red"}]}]
    objs_p = [obj_track("lead", "vehicle", 18.0, -1.75, 8.0, 0.0), static("cone_s", 30.0, -6.5),
              obj_track("ped_s", "pedestrian", 47.0, -9.6, 0.0, 1.2, length=0.6, width=0.6)]
    scp = scene("hand_synthetic_prev", "prev frame (0.5 s earlier) of hand_synthetic", (-5.0, -1.15, 0.05, v),
                objs_p, lights_p, mp, route(jx), cands, plan(v, -1.0, -0.6, (0.0, 2.0)), None,
                history(v, x_now=-5.0, y=-1.15), kind="synthetic")
    scp["candidates"]["npy"] = "hand_synthetic_candidates.npy"
    with open(os.path.join(OUT, "synthetic_prev.json"), "w") as f:
        json.dump(scp, f, separators=(",", ":"))
        f.write("\n")

    # ---- big vehicle: a long, wide van
    v = 8.0
    mp = build_map(carpark=rect(20.0, 50.0, -30.0, -7.0))
    van = {"width": 2.55, "front_length": 5.9, "rear_length": 1.6, "wheel_base": 4.3}
    objs = [obj_track("lead", "vehicle", 15.5, -1.75, 6.0, 0.0),
            static("cone_v", 26.0, -4.6), obj_track("next_v", "vehicle", -9.0, -5.25, 9.5, 0.0)]
    cands = np.concatenate([np.asarray(hand_candidates(v, [plan(v, -1.2), plan(v, -0.9, -2.0, (0.5, 2.0))])),
                            vocab_subset(128, 19)], axis=0)
    sc = scene("hand_big_vehicle", "ego.vehicle is a 7.5 m x 2.55 m van, not the Pacifica", (0.0, -1.75, 0.0, v),
               objs, lights_none, mp, route(), cands, plan(v, -1.0), plan(v, -1.0), history(v), vehicle=van)
    counts["big_vehicle"] = write("big_vehicle", sc, cands)

    total = sum(counts.values())
    for k, n in counts.items():
        print(f"{k}: {n} candidates")
    print(f"total {total}")


if __name__ == "__main__":
    main()
