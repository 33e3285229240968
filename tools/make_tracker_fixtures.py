#!/usr/bin/python3
"""Tracked states from NAVSIM's own PDM simulator (BatchLQRTracker driving
BatchKinematicBicycleModel, navsim/planning/simulation/planner/pdm_planner/
simulation/), imported from a NAVSIM source snapshot with the same loader
as tools/navsim_oracle.py, for tests/metrics/tracker_test.cc.

Regenerate (Debian's python3-numpy, python3-scipy, python3-shapely,
python3-pandas; NAVSIM 0a380a9 and nuplan-devkit v1.2 checkouts):
    /usr/bin/python3 tools/make_tracker_fixtures.py --navsim DIR --nuplan DIR \\
        > tests/fixtures/tracker/cases.json
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from navsim_oracle import bridge  # noqa: E402

DT = 0.1
COLUMNS = ["x", "y", "heading", "vx", "vy", "ax", "ay", "steering", "steering_rate", "yaw_rate", "yaw_acc"]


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


def specs():
    rng = np.random.default_rng(7)
    out = [
        ("straight", [0, 0, 0, 10, 0, 0, 0], lambda t: (10 * t, 0.0, 0.0), None),
        ("lane_change", [0, 0, 0, 10, 0, 0, 0], lane_change(10, 3.5, 2.5), None),
        ("brake_to_stop", [0, 0, 0, 5, 0, 0, 0], lambda t: (5 * min(t, 2) - 1.25 * min(t, 2) ** 2, 0.0, 0.0), None),
        ("turn", [5, -3, 1.0, 6, 0.1, 0.5, 0.2], lambda t: (8 * np.sin(0.4 * t), 8 * (1 - np.cos(0.4 * t)), 0.4 * t), None),
        ("standing", [1, 2, -2.5, 0, 0, 0, 0], lambda t: (0.0, 0.0, 0.0), None),
        ("creep_start", [0, 0, 3.1, 0.1, 0, 0, 0], lambda t: (0.5 * t * t, 0.0, 0.0), None),
        ("stop_and_go", [0, 0, 0.3, 3, 0, -1, 0], lambda t: (max(3 * t - 1.5 * t * t, 0.0) if t < 1 else 1.5 + 0.6 * (t - 1) ** 2, 0.0, 0.0), None),
        # A moving ego given a standstill plan with micrometre noise (GTRS vocabularies
        # have hundreds): the ill-conditioned curvature fit steers the LQR.
        ("moving_ego_standstill_plan", [3, 1, 0.4, 8, 0, 0, 0],
         lambda t: (2e-5 * np.sin(7 * t), -3e-5 * t, 1e-5 * np.cos(5 * t)), None),
        # The bicycle integrates with the ego's own wheel base, the LQR with the Pacifica's.
        ("turn_long_wheel_base", [0, 0, 0, 7, 0, 0, 0], lambda t: (10 * np.sin(0.5 * t), 10 * (1 - np.cos(0.5 * t)), 0.5 * t), 3.9),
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
        out.append((f"random_{k}", ego, f, None))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--navsim", required=True)
    ap.add_argument("--nuplan", required=True)
    args = ap.parse_args()
    bridge.load_navsim(args.navsim, args.nuplan)
    from nuplan.common.actor_state.ego_state import EgoState
    from nuplan.common.actor_state.state_representation import StateSE2, StateVector2D, TimePoint
    from nuplan.common.actor_state.vehicle_parameters import get_pacifica_parameters, VehicleParameters
    from nuplan.planning.simulation.trajectory.trajectory_sampling import TrajectorySampling
    from navsim.planning.simulation.planner.pdm_planner.simulation.pdm_simulator import PDMSimulator
    from navsim.planning.simulation.planner.pdm_planner.utils.pdm_enums import StateIndex

    simulator = PDMSimulator(TrajectorySampling(num_poses=40, interval_length=DT))
    cases = []
    for name, ego, fn, wheel_base in specs():
        ego = np.array(ego, dtype=float)
        poses = reference(ego, fn)
        p = get_pacifica_parameters()
        vehicle = p if wheel_base is None else VehicleParameters(
            width=p.width, front_length=p.front_length, rear_length=p.rear_length, cog_position_from_rear_axle=p.cog_position_from_rear_axle,
            wheel_base=wheel_base, vehicle_name="long", vehicle_type="gen1", height=p.height)
        state = EgoState.build_from_rear_axle(
            rear_axle_pose=StateSE2(*ego[:3]), rear_axle_velocity_2d=StateVector2D(ego[3], ego[4]),
            rear_axle_acceleration_2d=StateVector2D(ego[5], ego[6]), tire_steering_angle=0.0,
            time_point=TimePoint(bridge.time_point_us(0.0)), vehicle_parameters=vehicle)
        proposal = np.zeros((1, 41, StateIndex.size()))
        proposal[0, :, :3] = poses
        states = simulator.simulate_proposals(proposal, state)[0]
        case = {"name": name, "ego": ego.tolist(), "reference": poses.tolist(), "states": states.tolist()}
        if wheel_base is not None:
            case["wheel_base"] = wheel_base
        cases.append(case)
    print(json.dumps({"columns": COLUMNS, "oracle": {"navsim": "0a380a9", "nuplan_devkit": "v1.2 ce3c323"},
                      "cases": cases}))


if __name__ == "__main__":
    main()
