#!/usr/bin/python3
"""Reference outputs of NAVSIM's PDM simulator (batch LQR tracker driving a
kinematic bicycle), written from NAVSIM's algorithm in plain NumPy, in its
own formulation: the profile fits solved with numpy.linalg.pinv on the full
normal matrices, the lateral LQR with the batch A, B, g products. The C++
tracker solves the curvature fit as a tridiagonal system instead; this
fixture checks that both give the same tracked states.

Regenerate (Debian's python3-numpy):
    /usr/bin/python3 tools/make_tracker_fixtures.py > tests/fixtures/tracker/cases.json
"""
import json

import numpy as np

DT = 0.1
WHEEL_BASE = 3.089
HORIZON = 10


def normalize(a):
    return np.arctan2(np.sin(a), np.cos(a))


def principal_value(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def fit_profiles(poses):
    """poses (41, 3) -> velocity (40,), curvature (40,)."""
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


def track(ego, poses):
    velocity, curvature = fit_profiles(poses)
    m = len(velocity)
    # state: x, y, heading, vx, vy, ax, ay, steering, steering_rate, yaw_rate, yaw_acc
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
        # bicycle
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


def reference(ego, fn):
    """fn(t) -> (x, y, heading) in the ego frame; global 41 reference poses."""
    x0, y0, h0 = ego[:3]
    out = [[x0, y0, h0]]
    for i in range(1, 41):
        lx, ly, lh = fn(i * DT)
        out.append([x0 + np.cos(h0) * lx - np.sin(h0) * ly, y0 + np.sin(h0) * lx + np.cos(h0) * ly, h0 + lh])
    return np.array(out)


def lane_change(v, dy, dur):
    def f(t):
        s = min(max(t / dur, 0.0), 1.0)
        y = dy * s * s * (3 - 2 * s)
        dydt = dy * 6 * s * (1 - s) / dur if t < dur else 0.0
        return v * t, y, np.arctan2(dydt, v)
    return f


def main():
    rng = np.random.default_rng(7)
    cases = []
    specs = [
        ("straight", [0, 0, 0, 10, 0, 0, 0], lambda t: (10 * t, 0.0, 0.0)),
        ("lane_change", [0, 0, 0, 10, 0, 0, 0], lane_change(10, 3.5, 2.5)),
        ("brake_to_stop", [0, 0, 0, 5, 0, 0, 0], lambda t: (5 * min(t, 2) - 1.25 * min(t, 2) ** 2, 0.0, 0.0)),
        ("turn", [5, -3, 1.0, 6, 0.1, 0.5, 0.2], lambda t: (8 * np.sin(0.4 * t), 8 * (1 - np.cos(0.4 * t)), 0.4 * t)),
        ("standing", [1, 2, -2.5, 0, 0, 0, 0], lambda t: (0.0, 0.0, 0.0)),
        ("creep_start", [0, 0, 3.1, 0.1, 0, 0, 0], lambda t: (0.5 * t * t, 0.0, 0.0)),
    ]
    for k in range(6):
        v = rng.uniform(0, 15)
        curv = rng.uniform(-0.08, 0.08)
        acc = rng.uniform(-2, 2)
        ego = [rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-3, 3), v + rng.uniform(-1, 1), 0, 0, 0]
        def f(t, v=v, curv=curv, acc=acc):
            s = max(v * t + 0.5 * acc * t * t, 0.0)
            if abs(curv) < 1e-9:
                return s, 0.0, 0.0
            return np.sin(curv * s) / curv, (1 - np.cos(curv * s)) / curv, curv * s
        specs.append((f"random_{k}", ego, f))
    for name, ego, fn in specs:
        ego = np.array(ego, dtype=float)
        poses = reference(ego, fn)
        states = track(ego, poses)
        cases.append({
            "name": name,
            "ego": ego.tolist(),
            "reference": poses.tolist(),
            "states": states.tolist(),
        })
    print(json.dumps({"columns": ["x", "y", "heading", "vx", "vy", "ax", "ay", "steering",
                                  "steering_rate", "yaw_rate", "yaw_acc"], "cases": cases}))


if __name__ == "__main__":
    main()
