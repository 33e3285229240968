"""GTRS Bench from Python: NAVSIM v2's EPDMS scored by the C++ engine.

    import numpy as np
    import gtrs_bench

    scene = gtrs_bench.read_scene("data/examples/grid_city/scene.json")
    vocab = gtrs_bench.load_vocabulary("data/vocab/gtrs_8192.npy")  # (8192, 40, 3) float32
    rows = gtrs_bench.score(scene, vocab.astype(np.float64), threads=2)
    rows["epdms"].argmax(), rows["nc"].mean()

score() returns one row per candidate, a NumPy structured array whose
fields are the keys of `gtrs-bench score --format json`: index, then the
metric version's columns (EC is NaN without `prev`). Candidates are in the
ego frame at t = 0, (N, P, 3) of x, y, heading at `interval` s steps;
float64 C-order arrays are read in place, others converted once. The GIL is
released while scoring, so Python threads may score scenes side by side.
Bad input raises gtrs_bench.InputError (a ValueError) naming where and what.

aggregate_two_stage(groups) takes, per stage-1 scene a, a dict:
    {"token": str, "now": row(a), "previous": row(b),
     "now_endpoint": (x, y), "previous_endpoint": (x, y),
     "followups_now": [{"token": str, "scores": row, "start": (x, y)}, ...],
     "followups_previous": [... the same count ...]}
where a row is anything indexed by the metric keys (a dict, or one row of
score()'s array), endpoints and starts are global positions of the rear
axle, and returns {"stage_one", "stage_two", "combined": {key: value},
"epdms": the final score, "groups": [per-group weights and rows]}.
"""

from ._engine import (  # noqa: F401
    METRIC_KEYS,
    InputError,
    Scene,
    aggregate_two_stage,
    load_vocabulary,
    read_scene,
    score,
)

__all__ = [
    "METRIC_KEYS",
    "InputError",
    "Scene",
    "aggregate_two_stage",
    "load_vocabulary",
    "read_scene",
    "score",
]
