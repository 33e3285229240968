#!/usr/bin/python3
"""Reference outputs of NAVSIM's PDM simulator (batch LQR tracker driving a
kinematic bicycle), from the NumPy transcription in navsim_reference.py, in
NAVSIM's own formulation: the profile fits solved with numpy.linalg.pinv on the full
normal matrices, the lateral LQR with the batch A, B, g products. The C++
tracker solves the curvature fit as a tridiagonal system instead; this
fixture checks that both give the same tracked states.

Regenerate (Debian's python3-numpy):
    /usr/bin/python3 tools/make_tracker_fixtures.py > tests/fixtures/tracker/cases.json
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from navsim_reference import COLUMNS, DT, track  # noqa: E402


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
    print(json.dumps({"columns": COLUMNS, "cases": cases}))


if __name__ == "__main__":
    main()
