"""NAVSIM v1.1's PDMS for an `epdms-scene/1` scene, with v1.1's own,
unmodified code (imported from a source snapshot at tag v1.1). As in
bridge.py, nothing here computes a metric: it builds the MetricCache that
v1.1's MetricCacheProcessor.compute_metric_cache would have written, with
v1.1's own methods where they exist, and calls v1.1's pdm_score.

v1.1 differs from v2 in what it caches: the observation is 5 s of 2 Hz
frames interpolated to 10 Hz (its _interpolate_gt_observation, on a
stand-in `self` with its _future_sampling of 50 x 0.1 s), without traffic
lights; there is no human trajectory, history, scene type or map
parameters. The scene's route lanes (the lanes of its route roadblocks)
stand in for PDM-Closed's route lane dictionary, as bridge.py does.

Call ``load_navsim_v1(navsim_dir, nuplan_dir)`` before anything else.
"""
import os
import sys
import types
import warnings

from . import bridge, shapely2_compat, stubs
from .bridge import N, time_point_us


def load_navsim_v1(navsim_dir, nuplan_dir):
    warnings.filterwarnings("ignore")
    for d, probe in ((navsim_dir, "navsim/evaluate/pdm_score.py"), (nuplan_dir, "nuplan/common/actor_state/ego_state.py")):
        if not os.path.isfile(os.path.join(d, probe)):
            raise SystemExit(f"navsim_oracle: {d} does not look like the right source tree (no {probe})")
    if os.path.exists(os.path.join(navsim_dir, "navsim/traffic_agents_policies")):
        raise SystemExit(f"navsim_oracle: {navsim_dir} is NAVSIM v2; --metric navsim-v1-pdms needs the v1.1 tag")
    shapely2_compat.install()
    bridge.STUBBED[:] = stubs.install()
    sys.path[:0] = [os.path.abspath(navsim_dir), os.path.abspath(nuplan_dir)]

    from nuplan.common.actor_state.agent import Agent
    from nuplan.common.actor_state.ego_state import EgoState
    from nuplan.common.actor_state.oriented_box import OrientedBox
    from nuplan.common.actor_state.scene_object import SceneObjectMetadata
    from nuplan.common.actor_state.state_representation import StateSE2, StateVector2D, TimePoint
    from nuplan.common.actor_state.static_object import StaticObject
    from nuplan.common.actor_state.tracked_objects import TrackedObjects
    from nuplan.common.actor_state.tracked_objects_types import TrackedObjectType
    from nuplan.common.actor_state.vehicle_parameters import VehicleParameters, get_pacifica_parameters
    from nuplan.common.maps.maps_datatypes import SemanticMapLayer, TrafficLightStatusData, TrafficLightStatusType
    from nuplan.planning.simulation.observation.observation_type import DetectionsTracks
    from nuplan.planning.simulation.trajectory.trajectory_sampling import TrajectorySampling

    from navsim.common.dataclasses import Trajectory
    from navsim.evaluate.pdm_score import pdm_score, transform_trajectory
    from navsim.planning.metric_caching.metric_cache import MetricCache
    from navsim.planning.metric_caching.metric_cache_processor import MetricCacheProcessor
    from navsim.planning.simulation.planner.pdm_planner.observation.pdm_occupancy_map import PDMDrivableMap
    from navsim.planning.simulation.planner.pdm_planner.scoring.pdm_scorer import PDMScorer
    from navsim.planning.simulation.planner.pdm_planner.simulation.pdm_simulator import PDMSimulator
    from navsim.planning.simulation.planner.pdm_planner.utils.pdm_path import PDMPath

    N.__dict__.update({k: v for k, v in locals().items() if k[0].isupper() or k in (
        "pdm_score", "transform_trajectory", "get_pacifica_parameters")})
    stubs.seal()
    import shapely.geometry

    N.Polygon = shapely.geometry.Polygon
    N.box = shapely.geometry.box


PROPOSAL_SAMPLING = dict(num_poses=40, interval_length=0.1)  # v1.1 default_scoring_parameters.yaml
FUTURE_SAMPLING = dict(num_poses=50, interval_length=0.1)  # v1.1 MetricCacheProcessor
MAP_RADIUS = 100  # v1.1 MetricCacheProcessor and PDM-Closed


def build_metric_cache_v1(scene):
    vehicle = bridge.vehicle_parameters(scene)
    e = scene["ego"]
    # The initial ego state as NAVSIM builds it from a log's ego status
    # (rear axle, ego-frame velocity and acceleration, steering angle 0).
    ego_state = N.EgoState.build_from_rear_axle(
        N.StateSE2(e["x"], e["y"], e["heading"]), tire_steering_angle=0.0, vehicle_parameters=vehicle,
        time_point=N.TimePoint(time_point_us(0.0)), rear_axle_velocity_2d=N.StateVector2D(e["vx"], e["vy"]),
        rear_axle_acceleration_2d=N.StateVector2D(e["ax"], e["ay"]))
    scenario = bridge.ScenarioStandIn(scene, ego_state)
    processor = types.SimpleNamespace(_future_sampling=N.TrajectorySampling(**FUTURE_SAMPLING),
                                      _proposal_sampling=N.TrajectorySampling(**PROPOSAL_SAMPLING),
                                      _map_radius=MAP_RADIUS)
    observation = N.MetricCacheProcessor._interpolate_gt_observation(processor, scenario)

    drivable = bridge.drivable_map(scenario, ego_state, MAP_RADIUS)

    route_lane_ids = []
    for rb_id in scene["route_roadblocks"]:
        for layer in (N.SemanticMapLayer.ROADBLOCK, N.SemanticMapLayer.ROADBLOCK_CONNECTOR):
            rb = scenario.map_api.get_map_object(rb_id, layer)
            if rb is not None:
                route_lane_ids += [lane.id for lane in rb.interior_edges if lane.id not in route_lane_ids]

    centerline = N.PDMPath([N.StateSE2(x, y, h) for x, y, h in scene["centerline"]])
    pdm = scene["pdm_closed"]
    trajectory = N.transform_trajectory(
        N.Trajectory(poses=pdm["poses"], trajectory_sampling=bridge.sampling(pdm["interval"], len(pdm["poses"]))),
        ego_state)
    return N.MetricCache(None, trajectory, ego_state, observation, centerline, route_lane_ids, drivable)


class ScorerV1:
    """v1.1's evaluation objects as its run_pdm_score instantiates them
    (default_scoring_parameters.yaml: PDMSimulator and PDMScorer with the
    default PDMScorerConfig)."""

    def __init__(self, scorer_vehicle=None):
        self.proposal_sampling = N.TrajectorySampling(**PROPOSAL_SAMPLING)
        self.simulator = N.PDMSimulator(proposal_sampling=self.proposal_sampling)
        extra = {} if scorer_vehicle is None else {"vehicle_parameters": scorer_vehicle}
        self.scorer = N.PDMScorer(proposal_sampling=self.proposal_sampling, **extra)

    def score(self, metric_cache, poses, interval):
        traj = N.Trajectory(poses=poses, trajectory_sampling=bridge.sampling(interval, len(poses)))
        r = N.pdm_score(metric_cache=metric_cache, model_trajectory=traj, future_sampling=self.proposal_sampling,
                        simulator=self.simulator, scorer=self.scorer)
        return {"nc": float(r.no_at_fault_collisions), "dac": float(r.drivable_area_compliance),
                "ddc": float(r.driving_direction_compliance), "ep": float(r.ego_progress),
                "ttc": float(r.time_to_collision_within_bound), "c": float(r.comfort), "pdms": float(r.score)}
