"""Builds NAVSIM's MetricCache for an `epdms-scene/1` scene and scores
candidates with NAVSIM's own, unmodified code (imported from a source
snapshot). Nothing here computes a metric: it only converts the scene into
the nuPlan / NAVSIM objects NAVSIM's metric caching would have produced,
through NAVSIM's own functions where they exist.

Call ``load_navsim(navsim_dir, nuplan_dir)`` once before anything else.
"""
import os
import sys
import types
import warnings

import numpy as np

from . import shapely2_compat, stubs

N = types.SimpleNamespace()  # the imported NAVSIM / nuPlan names
STUBBED = []
T0_US = 100_000_000  # the scene's "now" as a nuPlan TimePoint; see time_point_us()
PREV_OFFSET_S = 0.5  # --prev is the scene 0.5 s earlier (README, docs/epdms.md)


def time_point_us(t_rel):
    """A scene time (s, relative to now) as a nuPlan time in microseconds.

    NAVSIM logs carry absolute timestamps; the scene has none, so "now" is put
    at 100 s. That base makes NAVSIM's own float-to-microsecond conversions
    (`_get_fixed_timesteps`, `get_trajectory_as_array`: int(t * 1e6)) land
    exactly on the 0.1 s / 0.5 s grid, as they do for most real logs (a
    different base can truncate a knot by 1 us and move poses by ~1e-5 m).
    """
    return int(round(T0_US + t_rel * 1e6))


def load_navsim(navsim_dir, nuplan_dir):
    warnings.filterwarnings("ignore")
    for d, probe in ((navsim_dir, "navsim/evaluate/pdm_score.py"), (nuplan_dir, "nuplan/common/actor_state/ego_state.py")):
        if not os.path.isfile(os.path.join(d, probe)):
            raise SystemExit(f"navsim_oracle: {d} does not look like the right source tree (no {probe})")
    shapely2_compat.install()
    STUBBED[:] = stubs.install()
    sys.path[:0] = [os.path.abspath(navsim_dir), os.path.abspath(nuplan_dir)]

    from nuplan.common.actor_state.agent import Agent
    from nuplan.common.actor_state.oriented_box import OrientedBox
    from nuplan.common.actor_state.scene_object import SceneObjectMetadata
    from nuplan.common.actor_state.state_representation import StateSE2, StateVector2D, TimePoint
    from nuplan.common.actor_state.static_object import StaticObject
    from nuplan.common.actor_state.tracked_objects import TrackedObjects
    from nuplan.common.actor_state.tracked_objects_types import TrackedObjectType
    from nuplan.common.actor_state.vehicle_parameters import VehicleParameters, get_pacifica_parameters
    from nuplan.common.maps.maps_datatypes import SemanticMapLayer, TrafficLightStatusData, TrafficLightStatusType
    from nuplan.planning.simulation.observation.observation_type import DetectionsTracks
    from nuplan.planning.simulation.trajectory.interpolated_trajectory import InterpolatedTrajectory
    from nuplan.planning.simulation.trajectory.trajectory_sampling import TrajectorySampling

    from navsim.common.dataclasses import EgoStatus, Trajectory
    from navsim.common.enums import SceneFrameType
    from navsim.evaluate.pdm_score import pdm_score, transform_trajectory
    from navsim.planning.metric_caching.metric_cache import MapParameters, MetricCache
    from navsim.planning.metric_caching.metric_cache_processor import MetricCacheProcessor
    from navsim.planning.scenario_builder.navsim_scenario_utils import ego_status_to_ego_state
    from navsim.planning.script.run_pdm_score import compute_final_scores
    from navsim.planning.simulation.planner.pdm_planner.observation.pdm_occupancy_map import PDMDrivableMap
    from navsim.planning.simulation.planner.pdm_planner.scoring.pdm_scorer import PDMScorer, PDMScorerConfig
    from navsim.planning.simulation.planner.pdm_planner.scoring.scene_aggregator import SceneAggregator
    from navsim.planning.simulation.planner.pdm_planner.simulation.pdm_simulator import PDMSimulator
    from navsim.planning.simulation.planner.pdm_planner.utils.pdm_path import PDMPath
    from navsim.traffic_agents_policies.log_replay_traffic_agents import LogReplayTrafficAgents

    N.__dict__.update({k: v for k, v in locals().items() if k[0].isupper() or k in (
        "pdm_score", "transform_trajectory", "ego_status_to_ego_state", "compute_final_scores",
        "get_pacifica_parameters")})
    stubs.seal()
    import shapely.geometry

    N.Polygon = shapely.geometry.Polygon
    N.box = shapely.geometry.box


# ------------------------------------------------------------- stand-ins
class MapObjectStandIn:
    """A map object as NAVSIM reads it from nuPlan's map API: id, polygon and,
    for roadblocks, interior_edges (their lanes / lane connectors)."""

    def __init__(self, id_, polygon, roadblock_id=None):
        self.id = id_
        self.polygon = polygon
        self.interior_edges = []
        self._roadblock_id = roadblock_id

    def get_roadblock_id(self):
        return self._roadblock_id


class MapApiStandIn:
    """The two queries of nuPlan's map API that NAVSIM's metric caching makes
    (get_map_object, get_proximal_map_objects), answered from the scene's
    polygons instead of nuPlan's map database. get_proximal_map_objects keeps
    nuPlan's GPKG semantics (nuplan_map.py): the objects of a layer whose
    geometry intersects the square patch of half-size `radius` around the
    point, in map order."""

    def __init__(self, scene):
        L = N.SemanticMapLayer
        self.layers = {L.ROADBLOCK: [], L.ROADBLOCK_CONNECTOR: [], L.INTERSECTION: [], L.CARPARK_AREA: []}
        by_id = {}
        for rb in scene["roadblocks"]:
            o = MapObjectStandIn(rb["id"], N.Polygon(rb["polygon"]))
            for lane in rb["lanes"]:
                o.interior_edges.append(MapObjectStandIn(lane["id"], N.Polygon(lane["polygon"]), rb["id"]))
            self.layers[L.ROADBLOCK_CONNECTOR if rb["connector"] else L.ROADBLOCK].append(o)
            by_id[rb["id"]] = o
        for a in scene["intersections"]:
            self.layers[L.INTERSECTION].append(MapObjectStandIn(a["id"], N.Polygon(a["polygon"])))
        for a in scene["carparks"]:
            self.layers[L.CARPARK_AREA].append(MapObjectStandIn(a["id"], N.Polygon(a["polygon"])))
        self.index = {layer: {o.id: o for o in objs} for layer, objs in self.layers.items()}
        self.map_name = "epdms-scene"

    def get_map_object(self, object_id, layer):
        return self.index.get(layer, {}).get(object_id)

    def get_proximal_map_objects(self, point, radius, layers):
        patch = N.box(point.x - radius, point.y - radius, point.x + radius, point.y + radius)
        return {layer: [o for o in self.layers.get(layer, []) if o.polygon.intersects(patch)] for layer in layers}


class ScenarioStandIn:
    """The parts of a NavSimScenario that NAVSIM's MetricCacheProcessor reads
    for the observation (_interpolate_gt_observation,
    _interpolate_traffic_light_status, _load_route_dicts): 2 Hz frames of
    tracked objects and traffic lights, the map API. A frame at t = 0.5 k
    holds every object whose knots span t, at its knot (or, for a scene whose
    knots run past the grid point, the linear interpolation between the two
    neighbouring knots, shorter-arc heading, which is what a log holding the
    object at that time would have recorded)."""

    database_interval = 0.5

    def __init__(self, scene, ego_state):
        self.scene = scene
        self.map_api = MapApiStandIn(scene)
        self._ego_state = ego_state

    @staticmethod
    def _state_at(states, t):
        if len(states) == 1 or abs(t - states[0]["t"]) < 1e-9:
            return states[0]
        for a, b in zip(states, states[1:]):
            if abs(t - b["t"]) < 1e-9:
                return b
            if a["t"] < t < b["t"]:
                f = (t - a["t"]) / (b["t"] - a["t"])
                dh = (b["heading"] - a["heading"] + np.pi) % (2 * np.pi) - np.pi
                return {k: a[k] + f * (b[k] - a[k]) for k in ("x", "y", "vx", "vy")} | {
                    "heading": a["heading"] + f * dh}
        return None

    def get_tracked_objects_at_iteration(self, iteration):
        t = iteration * self.database_interval
        tracked = []
        types_ = {"vehicle": N.TrackedObjectType.VEHICLE, "pedestrian": N.TrackedObjectType.PEDESTRIAN,
                  "bicycle": N.TrackedObjectType.BICYCLE, "static": N.TrackedObjectType.GENERIC_OBJECT}
        for o in self.scene["objects"]:
            st = o["states"]
            if len(st) > 1 and not (st[0]["t"] - 1e-9 <= t <= st[-1]["t"] + 1e-9):
                continue
            if len(st) == 1 and iteration != 0:
                # a single-state object is put in the first frame only; NAVSIM's
                # interpolation keeps an object seen in one frame at every step
                # (start_time == end_time), as the scene format says.
                continue
            s = self._state_at(st, t)
            box = N.OrientedBox(N.StateSE2(s["x"], s["y"], s["heading"]), o["length"], o["width"], 1.5)
            meta = N.SceneObjectMetadata(N.TimePoint(time_point_us(t)).time_us, token=o["id"], track_id=None,
                                         track_token=o["id"])
            if o["type"] == "static":
                tracked.append(N.StaticObject(types_["static"], box, meta))
            else:
                tracked.append(N.Agent(types_[o["type"]], box, N.StateVector2D(s["vx"], s["vy"]), meta))
        return N.DetectionsTracks(N.TrackedObjects(tracked))

    def get_traffic_light_status_at_iteration(self, iteration):
        t = iteration * self.database_interval
        status = {"red": N.TrafficLightStatusType.RED, "yellow": N.TrafficLightStatusType.YELLOW,
                  "green": N.TrafficLightStatusType.GREEN, "unknown": N.TrafficLightStatusType.UNKNOWN}
        out = []
        for tl in self.scene["traffic_lights"]:
            state = None
            for te, s in tl["states"]:
                if te <= t + 1e-9:
                    state = s
            if state is not None:
                out.append(N.TrafficLightStatusData(status[state], tl["lane"], time_point_us(t)))
        return iter(out)

    @property
    def initial_tracked_objects(self):
        return self.get_tracked_objects_at_iteration(0)


# ------------------------------------------------------------- metric cache
def vehicle_parameters(scene):
    pac = N.get_pacifica_parameters()
    v = scene["ego"]["vehicle"]
    if v is None or (v["width"], v["front_length"], v["rear_length"], v["wheel_base"]) == (
        pac.width, pac.front_length, pac.rear_length, pac.wheel_base
    ):
        return pac
    # Fields the scene does not carry (centre of gravity, height) keep the
    # Pacifica's values; neither is read on the scoring path.
    return N.VehicleParameters(width=v["width"], front_length=v["front_length"], rear_length=v["rear_length"],
                               cog_position_from_rear_axle=pac.cog_position_from_rear_axle,
                               wheel_base=v["wheel_base"], vehicle_name="epdms-scene", vehicle_type="epdms-scene",
                               height=pac.height)


def _ego_state(st, vehicle, t_rel):
    status = N.EgoStatus(ego_pose=np.array([st["x"], st["y"], st["heading"]], dtype=np.float64),
                         ego_velocity=np.array([st["vx"], st["vy"]], dtype=np.float64),
                         ego_acceleration=np.array([st["ax"], st["ay"]], dtype=np.float64),
                         driving_command=np.zeros(4, dtype=int), in_global_frame=True)
    # NAVSIM's own conversion: steering angle 0 (the logged one is not used)
    return N.ego_status_to_ego_state(status, vehicle, N.TimePoint(time_point_us(t_rel)))


def sampling(interval, n_poses):
    return N.TrajectorySampling(num_poses=int(n_poses), interval_length=float(interval))


PROPOSAL_SAMPLING = dict(num_poses=40, interval_length=0.1)  # NAVSIM's default_common.yaml


def drivable_map(scenario, ego_state, radius):
    """PDMDrivableMap.from_simulation on the scene's map, plus its drivable
    areas. nuPlan maps give NAVSIM no generic drivable-area layer
    (from_simulation queries roadblocks, connectors, intersections, car parks
    only); the scorer does count SemanticMapLayer.DRIVABLE_AREA polygons, so
    the scene's are appended under that layer through the constructor."""
    drivable = N.PDMDrivableMap.from_simulation(scenario.map_api, ego_state, radius)
    if not scenario.scene["drivable_areas"]:
        return drivable
    centre = ego_state.center.point
    patch = N.box(centre.x - radius, centre.y - radius, centre.x + radius, centre.y + radius)
    extra = [(a["id"], N.Polygon(a["polygon"])) for a in scenario.scene["drivable_areas"]]
    extra = [(i, p) for i, p in extra if p.intersects(patch)]
    return N.PDMDrivableMap(list(drivable.tokens) + [i for i, _ in extra],
                            list(drivable.map_types) + [N.SemanticMapLayer.DRIVABLE_AREA] * len(extra),
                            list(drivable._geometries) + [p for _, p in extra])


def build_metric_cache(scene):
    """The MetricCache NAVSIM's MetricCacheProcessor would have written for
    this scene (with the scene's PDM-Closed output, route and centerline in
    place of running PDM-Closed on a nuPlan map)."""
    vehicle = vehicle_parameters(scene)
    ego_state = _ego_state(scene["ego"], vehicle, 0.0)
    scenario = ScenarioStandIn(scene, ego_state)
    proposal_sampling = N.TrajectorySampling(**PROPOSAL_SAMPLING)
    # NAVSIM's MetricCacheProcessor methods, called on a stand-in `self` that
    # holds only the attributes they read (its __init__ builds a PDM-Closed
    # planner, which needs nuPlan's map).
    processor = types.SimpleNamespace(_proposal_sampling=proposal_sampling, _map_radius=100)
    P = N.MetricCacheProcessor
    _, route_lane_dict = P._load_route_dicts(processor, scenario, scene["route_roadblocks"])
    detections = P._interpolate_gt_observation(processor, scenario)
    lights = P._interpolate_traffic_light_status(processor, scenario)
    observation = P._build_pdm_observation(processor, interpolated_detection_tracks=detections,
                                           interpolated_traffic_light_data=lights, route_lane_dict=route_lane_dict)

    drivable = drivable_map(scenario, ego_state, processor._map_radius)

    centerline = N.PDMPath([N.StateSE2(x, y, h) for x, y, h in scene["centerline"]])

    pdm = scene["pdm_closed"]
    trajectory = N.transform_trajectory(
        N.Trajectory(poses=pdm["poses"], trajectory_sampling=sampling(pdm["interval"], len(pdm["poses"]))), ego_state)

    history = scene["history"]
    past = None
    if len(history) >= 2:
        past = N.InterpolatedTrajectory([_ego_state(h, vehicle, h["t"]) for h in history])

    human = None
    if scene["human"] is not None and scene["kind"] == "original":
        h = scene["human"]
        human = N.Trajectory(poses=h["poses"], trajectory_sampling=sampling(h["interval"], len(h["poses"])))

    return N.MetricCache(
        file_path=None,
        log_name=scene["token"],
        timepoint=ego_state.time_point,
        scene_type=N.SceneFrameType.ORIGINAL if scene["kind"] == "original" else N.SceneFrameType.SYNTHETIC,
        trajectory=trajectory,
        human_trajectory=human,
        past_human_trajectory=past,
        ego_state=ego_state,
        observation=observation,
        centerline=centerline,
        route_lane_ids=list(route_lane_dict.keys()),
        drivable_area_map=drivable,
        past_detections_tracks=[],
        current_tracked_objects=[scenario.initial_tracked_objects],
        future_tracked_objects=detections[1:],
        map_parameters=N.MapParameters(map_root="", map_version="", map_name=scenario.map_api.map_name),
    )


# ------------------------------------------------------------- scoring
class Scorer:
    """NAVSIM's evaluation objects as run_pdm_score instantiates them from its
    default config (simulator, scorer with pdm_scorer.yaml, log replay)."""

    def __init__(self, human_filter=True, scorer_vehicle=None):
        """scorer_vehicle: None for NAVSIM's default (pdm_scorer.yaml sets no
        vehicle_parameters, so PDMScorer scores the Pacifica's box whatever the
        ego), or VehicleParameters to pass to PDMScorer's constructor."""
        self.proposal_sampling = N.TrajectorySampling(**PROPOSAL_SAMPLING)
        self.simulator = N.PDMSimulator(proposal_sampling=self.proposal_sampling)
        # pdm_scorer.yaml: PDMScorerConfig defaults with human_penalty_filter: True
        self.config = N.PDMScorerConfig(human_penalty_filter=human_filter)
        extra = {} if scorer_vehicle is None else {"vehicle_parameters": scorer_vehicle}
        self.scorer = N.PDMScorer(proposal_sampling=self.proposal_sampling, config=self.config, **extra)
        self.policy = N.LogReplayTrafficAgents(self.proposal_sampling)

    def score(self, metric_cache, poses, interval):
        traj = N.Trajectory(poses=poses, trajectory_sampling=sampling(interval, len(poses)))
        return N.pdm_score(metric_cache=metric_cache, model_trajectory=traj, future_sampling=self.proposal_sampling,
                           simulator=self.simulator, scorer=self.scorer, traffic_agents_policy=self.policy)

    def two_frame_comfort(self, now_states, prev_states):
        """EC as SceneAggregator computes it (one-stage aggregation of a
        (now, previous) pair 0.5 s apart)."""
        import pandas as pd

        # run_pdm_score stores metric_cache.timepoint.time_s as "start_time";
        # only the difference (0.5 s) is read.
        t_now = time_point_us(0.0) / 1e6
        df = pd.DataFrame({"ego_simulated_states": [now_states, prev_states],
                           "start_time": [t_now, t_now - PREV_OFFSET_S]}, index=["now", "prev"])
        agg = N.SceneAggregator(now_frame="now", previous_frame="prev", score_df=df,
                                proposal_sampling=self.proposal_sampling)
        updates = agg.aggregate_scores(one_stage_only=True)
        return float(updates.set_index("token").loc["now", "two_frame_extended_comfort"])

    def final_score(self, row, ec):
        """run_pdm_score.compute_final_scores on this candidate's row, with EC
        injected (the /16 form). Without a previous frame there is no EC:
        the row is scored with NAVSIM's PDMScorerConfig(
        two_frame_extended_comfort_weight=0) weights, the /14 form."""
        df = row.copy()
        if ec is None:
            cfg = N.PDMScorerConfig(human_penalty_filter=self.config.human_penalty_filter,
                                    two_frame_extended_comfort_weight=0.0)
            df.at[0, "weighted_metrics_array"] = cfg.weighted_metrics_array
            df["two_frame_extended_comfort"] = 0.0
        else:
            df["two_frame_extended_comfort"] = ec
        df["token"] = "candidate"
        return float(N.compute_final_scores(df)["score"].iloc[0])
