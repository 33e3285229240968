#!/usr/bin/python3
"""The constant-velocity baseline as an external planner, in NumPy: the
ego's speed now, held for 4 s straight ahead. Its plans equal the built-in
`constant-velocity` planner's bit for bit (the same operations in the same
order: speed = hypot(vx, vy), x_k = speed * k * 0.1).

    gtrs-bench run --suite scenarios/suites/default.json --planner external \\
        --planner-cmd "python3 python/examples/constant_velocity_planner.py"
"""
import os
import sys

import numpy as np

# The package from the build tree when it is not installed.
sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "build", "python"))
from gtrs_bench.planner_server import Planner, serve  # noqa: E402

STEPS = np.arange(1, 41, dtype=np.float64)


class ConstantVelocity(Planner):
    name = "constant-velocity-numpy"
    version = "1"
    needs_map = False  # smaller requests: it looks at the ego only

    def plan(self, request):
        speed = np.hypot(request.ego.vx, request.ego.vy)
        x = speed * STEPS * 0.1
        zeros = np.zeros_like(x)
        return np.stack([x, zeros, zeros], axis=1)


if __name__ == "__main__":
    serve(ConstantVelocity())
