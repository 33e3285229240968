#!/usr/bin/python3
"""Writes tests/fixtures/savgol/cases.json: scipy savgol_filter reference outputs.

Regenerate (from the repository root, with Debian's scipy, not a pyenv python):

    /usr/bin/python3 tools/make_savgol_fixtures.py

The output is deterministic (seeded RNG, sorted keys); floats are written with
repr precision so the C++ test can compare to ~1e-12. Each case references a
signal by name so inputs are stored once, which keeps the file small.
"""

import json
import os
import sys

import numpy as np
import scipy
from scipy.signal import savgol_filter

LENGTHS = [5, 8, 14, 36, 55]
# (window_length, polyorder, deriv) as used by the EPDMS metrics.
COMBOS = [(8, 2, 0), (15, 2, 1), (5, 2, 1), (5, 3, 2), (5, 2, 2)]
DELTAS = [0.1, 1.0]


def make_signals(rng):
    """Returns {name: list of float} with random, smooth and large-offset signals."""
    signals = {}
    for n in LENGTHS:
        t = np.arange(n) * 0.1
        signals[f"random_n{n}"] = rng.standard_normal(n)
        signals[f"smooth_n{n}"] = np.sin(1.3 * t) + 0.2 * t**2 - 0.5 * np.cos(3.1 * t)
        # Large absolute values (e.g. map coordinates) with small noise: checks
        # the relative error regime and cancellation in derivatives.
        signals[f"offset_n{n}"] = 350.0 + 12.0 * t + 0.01 * rng.standard_normal(n)
    return signals


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out_path = os.path.join(root, "tests", "fixtures", "savgol", "cases.json")

    rng = np.random.default_rng(20240611)
    signals = make_signals(rng)

    cases = []
    for name in sorted(signals, key=lambda s: (len(signals[s]), s)):
        x = signals[name]
        n = len(x)
        for window, polyorder, deriv in COMBOS:
            # The metrics shrink the window to the signal length for short inputs.
            w = min(window, n)
            if polyorder >= w:
                continue
            for delta in DELTAS:
                y = savgol_filter(x, w, polyorder, deriv=deriv, delta=delta, mode="interp")
                cases.append({
                    "signal": name,
                    "window_length": w,
                    "polyorder": polyorder,
                    "deriv": deriv,
                    "delta": delta,
                    "expected": [float(v) for v in y],
                })

    doc = {
        "generator": "tools/make_savgol_fixtures.py",
        "scipy_version": scipy.__version__,
        "numpy_version": np.__version__,
        "signals": {k: [float(v) for v in signals[k]] for k in sorted(signals)},
        "cases": cases,
    }
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    with open(out_path, "w") as f:
        # json uses float.__repr__, i.e. the shortest string that round-trips.
        json.dump(doc, f, indent=None, separators=(",", ":"), sort_keys=True)
        f.write("\n")
    print(f"wrote {len(cases)} cases to {out_path}", file=sys.stderr)


if __name__ == "__main__":
    main()
