#!/usr/bin/python3
"""NAVSIM oracle: scores the candidates of an `epdms-scene/1` scene with
NAVSIM's OWN, UNMODIFIED scoring code, imported from source snapshots, to
make parity fixtures for the C++ engine (tests/fixtures/parity/).

    /usr/bin/python3 tools/navsim_oracle.py --navsim DIR --nuplan DIR SCENE.json
        [--prev PREV.json] [--every K | --indices i,j,...] [--jobs N]
        [--no-human-filter] [--scorer-vehicle pacifica|scene] [--out FILE]
        [--metric navsim-v2-epdms|navsim-v2-epdms-pre151|navsim-v1-pdms] [--navsim-commit C]
        > expected.json

--metric picks the NAVSIM tree's version (docs/epdms.md, "Metric
versions"): navsim-v2-epdms wants 0a380a9 (the default), -pre151 wants
8021f91 (359c7f7^, before the human-filter fix; the same bridge, NAVSIM's
own pre-fix pdm_score), navsim-v1-pdms wants tag v1.1 (bridge_v1.py: v1.1's
metric cache and pdm_score; output keys nc, dac, ddc, ep, ttc, c, pdms).
--navsim-commit is recorded in the output.

DIR are checkouts of autonomousvision/navsim at 0a380a9063d7162ec93d0f51e9990ebac585f720
and motional/nuplan-devkit at nuplan-devkit-v1.2 (ce3c323af01c0d7ec5672f7832ef53f9c679aab0);
they are put on sys.path and imported. No NAVSIM or nuPlan code lives in
this project.

Python: Debian 12's /usr/bin/python3 (3.11) with Debian's python3-numpy
(1.24), python3-scipy (1.10), python3-shapely (1.8.5), python3-pandas (1.5).
Nothing else is needed.

What runs, per candidate (all NAVSIM functions, called as run_pdm_score
calls them, with NAVSIM's default evaluation config: proposal sampling 40 x
0.1 s, PDMScorerConfig defaults with pdm_scorer.yaml's
human_penalty_filter: True, the Pacifica in PDMScorer, non-reactive log
replay):
  * navsim.evaluate.pdm_score.pdm_score(metric_cache, Trajectory, ...,
    PDMSimulator, PDMScorer, LogReplayTrafficAgents): transform_trajectory,
    get_trajectory_as_array, PDMSimulator.simulate_proposals on [PDM-Closed,
    candidate] (BatchLQRTracker + BatchKinematicBicycleModel), the traffic
    policy, PDMScorer.score_proposals, and for original scenes the human
    filter (the human trajectory simulated and scored, zero sub-scores
    lifted to 1 in the candidate's row);
  * with --prev: the same pdm_score on the previous scene's metric cache for
    candidate i, then SceneAggregator(...).aggregate_scores(one_stage_only=
    True), i.e. _compute_two_frame_comfort -> ego_is_two_frame_extended_comfort
    on the two simulated state arrays (start times 0.5 s apart);
  * run_pdm_score.compute_final_scores on the candidate's row with EC
    injected: the EPDMS in the /16 form. Without --prev, `ec` is null and the
    score is compute_final_scores with the weights of
    PDMScorerConfig(two_frame_extended_comfort_weight=0), the /14 form.

The MetricCache is built as NAVSIM's MetricCacheProcessor builds it, with
its own methods where they exist (tools/navsim_oracle/bridge.py):
  * ego_state: navsim_scenario_utils.ego_status_to_ego_state (rear axle,
    ego-frame velocity/acceleration, steering angle 0 as NAVSIM sets it),
    with the scene's `ego.vehicle` as nuPlan VehicleParameters (the Pacifica
    object itself when the dimensions are the Pacifica's);
  * observation: MetricCacheProcessor._interpolate_gt_observation (2 Hz
    frames -> StateInterpolator -> 10 Hz Agents / StaticObjects),
    _interpolate_traffic_light_status, _load_route_dicts and
    _build_pdm_observation (PDMObservation with red route connectors per
    step), called on a stand-in `self` holding the sampling and map radius;
  * drivable_area_map: PDMDrivableMap.from_simulation on a map-API stand-in
    (lanes, lane connectors, roadblocks, roadblock connectors,
    intersections, car parks under NAVSIM's SemanticMapLayers);
  * centerline: PDMPath(route.centerline); route_lane_ids: the lanes of the
    route roadblocks (_load_route_dicts);
  * trajectory: transform_trajectory(scene's pdm_closed) (an
    InterpolatedTrajectory, as PDM-Closed's output is);
  * past_human_trajectory: InterpolatedTrajectory of the `history` EgoStates;
  * human_trajectory: Trajectory(human); scene_type from `kind`.

Stand-ins (and nothing else) replace:
  * third-party modules imported at module level but never called on the
    scoring path (tools/navsim_oracle/stubs.py; each inserted only when the
    module is not installed, and sealed after import so that any use
    raises): geopandas, pyogrio, rasterio(.errors), cv2, PIL(.Image),
    matplotlib(.pyplot), pyquaternion, pytest, aioboto3, boto3,
    botocore(.config, .errorfactory, .exceptions), urllib3, requests,
    retry, aiofiles(.os), tqdm, psutil, hydra(.utils), omegaconf, torch,
    pytorch_lightning (and their submodules);
  * Shapely 2 API on Shapely 1.8 (tools/navsim_oracle/shapely2_compat.py):
    shapely.creation.polygons/linestrings, top-level Point/LineString/
    Polygon, STRtree(geoms, node_capacity).query(geom|array, predicate)
    returning indices, vectorised LineString.project;
  * nuPlan's map database and NAVSIM's scenario (bridge.MapApiStandIn,
    bridge.ScenarioStandIn): the scene's polygons and 2 Hz frames.

A non-Pacifica `ego.vehicle` goes where NAVSIM puts the ego's
VehicleParameters: into the EgoState, hence the bicycle model
(PDMSimulator sets it from the initial state), the human/PDM trajectories'
EgoStates and the log-replay t = 0 overlap filter. NAVSIM's LQR tracker
keeps the Pacifica wheel base, ego_is_comfortable the Pacifica geometry, and
PDMScorer, with pdm_scorer.yaml's config, scores the Pacifica's box
whatever the ego; --scorer-vehicle scene passes the scene's vehicle to
PDMScorer's constructor instead (a non-default configuration, recorded in
the output as "scorer_vehicle").

Scene features NAVSIM cannot express are refused or reported on stderr:
object / light knots off the 0.5 s grid are refused (NAVSIM's metric cache
samples at 2 Hz); a multi-state object seen in only one 2 Hz frame within
0 ... 4 s is kept at every step by NAVSIM (warned); an object id containing
"red_light" is treated by NAVSIM as a red light (warned).

Output: {"token", "oracle": {...}, "human_filter", "indices",
"candidates": [{"nc","dac","ddc","tlc","ep","ttc","lk","hc","ec","epdms"}]},
floats written with repr (json), nothing rounded.
"""
import argparse
import json
import multiprocessing
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from navsim_oracle import bridge, bridge_v1  # noqa: E402
from navsim_oracle.scene import SceneError, load_scene  # noqa: E402

ORACLE = {"navsim": "0a380a9", "nuplan_devkit": "v1.2 ce3c323"}
V1 = "navsim-v1-pdms"

_G = {}  # per-process state (set before forking)


def _score_one(i):
    scorer, mc, scene = _G["scorer"], _G["mc"], _G["scene"]
    c = scene["candidates"]
    if _G["metric"] == V1:
        return scorer.score(mc, c["poses"][i], c["interval"])
    row, states = scorer.score(mc, c["poses"][i], c["interval"])
    ec = None
    if _G.get("prev_mc") is not None:
        pc = _G["prev_scene"]["candidates"]
        # Only the simulated states of the previous frame are used; they do not
        # depend on the human filter, so that frame is scored without it.
        _, prev_states = _G["prev_scorer"].score(_G["prev_mc"], pc["poses"][i], pc["interval"])
        ec = scorer.two_frame_comfort(states, prev_states)
    r = row.iloc[0]
    return {
        "nc": float(r["no_at_fault_collisions"]),
        "dac": float(r["drivable_area_compliance"]),
        "ddc": float(r["driving_direction_compliance"]),
        "tlc": float(r["traffic_light_compliance"]),
        "ep": float(r["ego_progress"]),
        "ttc": float(r["time_to_collision_within_bound"]),
        "lk": float(r["lane_keeping"]),
        "hc": float(r["history_comfort"]),
        "ec": ec,
        "epdms": scorer.final_score(row, ec),
    }


def _score_chunk(indices):
    return [_score_one(i) for i in indices]


def _warn_quirks(scene):
    for k, o in enumerate(scene["objects"]):
        st = o["states"]
        if "red_light" in o["id"]:
            print(f"navsim_oracle: warning: {scene['path']}: objects[{k}].id {o['id']!r} contains \"red_light\"; "
                  "NAVSIM skips such tokens in NC and TTC", file=sys.stderr)
        if len(st) > 1:
            frames = [j for j in range(9) if st[0]["t"] - 1e-9 <= j * 0.5 <= st[-1]["t"] + 1e-9]
            if len(frames) == 1:
                print(f"navsim_oracle: warning: {scene['path']}: objects[{k}] ({o['id']}) spans one 2 Hz frame "
                      f"(t = {frames[0] * 0.5}); NAVSIM's metric cache then keeps it at every step", file=sys.stderr)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--navsim", required=True, help="navsim source tree (commit 0a380a9)")
    ap.add_argument("--nuplan", required=True, help="nuplan-devkit source tree (v1.2)")
    ap.add_argument("--prev", help="the scene 0.5 s earlier, same candidates (adds EC)")
    sel = ap.add_mutually_exclusive_group()
    sel.add_argument("--every", type=int, default=None, help="score candidates 0, K, 2K, ...")
    sel.add_argument("--indices", help="comma-separated candidate indices")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--no-human-filter", action="store_true")
    ap.add_argument("--scorer-vehicle", choices=("pacifica", "scene"), default="pacifica",
                    help="ego box PDMScorer scores: NAVSIM's default config uses the Pacifica whatever the "
                         "ego (default); `scene` passes the scene's ego.vehicle to PDMScorer")
    ap.add_argument("--out", help="write here instead of stdout")
    ap.add_argument("--metric", choices=("navsim-v2-epdms", "navsim-v2-epdms-pre151", V1), default="navsim-v2-epdms")
    ap.add_argument("--navsim-commit", default=ORACLE["navsim"], help="the NAVSIM tree's commit, for the record")
    args = ap.parse_args(argv)

    v1 = args.metric == V1
    if v1 and args.prev:
        print("navsim_oracle: --prev: navsim-v1-pdms has no extended comfort", file=sys.stderr)
        return 2
    (bridge_v1.load_navsim_v1 if v1 else bridge.load_navsim)(args.navsim, args.nuplan)
    human_filter = not args.no_human_filter and not v1
    try:
        scene = load_scene(args.scene, need_human=human_filter)
        prev = load_scene(args.prev, need_human=False) if args.prev else None
    except SceneError as e:
        print(f"navsim_oracle: {e}", file=sys.stderr)
        return 2
    n = scene["candidates"]["poses"].shape[0]
    if prev is not None and prev["candidates"]["poses"].shape[0] != n:
        print(f"navsim_oracle: {args.prev}: candidates: {prev['candidates']['poses'].shape[0]} candidates, "
              f"the scene has {n} (EC pairs candidate i with candidate i)", file=sys.stderr)
        return 2
    if args.indices:
        try:
            indices = [int(x) for x in args.indices.split(",") if x.strip()]
        except ValueError:
            print(f"navsim_oracle: --indices: not a list of integers: {args.indices!r}", file=sys.stderr)
            return 2
        bad = [i for i in indices if not 0 <= i < n]
        if bad:
            print(f"navsim_oracle: --indices: {bad[0]} out of range (0 ... {n - 1})", file=sys.stderr)
            return 2
    else:
        every = args.every or 1
        if every < 1:
            print("navsim_oracle: --every must be >= 1", file=sys.stderr)
            return 2
        indices = list(range(0, n, every))
    _warn_quirks(scene)
    if prev is not None:
        _warn_quirks(prev)

    _G["scene"], _G["prev_scene"], _G["metric"] = scene, prev, args.metric
    scorer_vehicle = bridge.vehicle_parameters(scene) if args.scorer_vehicle == "scene" else None
    if v1:
        _G["mc"] = bridge_v1.build_metric_cache_v1(scene)
        _G["scorer"] = bridge_v1.ScorerV1(scorer_vehicle=scorer_vehicle)
    else:
        _G["mc"] = bridge.build_metric_cache(scene)
        _G["prev_mc"] = bridge.build_metric_cache(prev) if prev is not None else None
        _G["scorer"] = bridge.Scorer(human_filter=human_filter, scorer_vehicle=scorer_vehicle)
        _G["prev_scorer"] = bridge.Scorer(human_filter=False, scorer_vehicle=scorer_vehicle)

    t0 = time.time()
    jobs = max(1, args.jobs)
    if jobs == 1 or len(indices) < 2:
        results = _score_chunk(indices)
    else:
        size = max(1, min(32, len(indices) // (4 * jobs) or 1))
        chunks = [indices[k:k + size] for k in range(0, len(indices), size)]
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            results = [r for part in pool.imap(_score_chunk, chunks) for r in part]
    dt = time.time() - t0
    print(f"navsim_oracle: {scene['token']}: {len(indices)} candidates in {dt:.1f} s "
          f"({1000 * dt / max(1, len(indices)) * jobs:.0f} ms per candidate per job, jobs {jobs}"
          f"{', with prev' if prev is not None else ''})", file=sys.stderr)

    out = {
        "token": scene["token"],
        "oracle": dict(ORACLE, navsim=args.navsim_commit),
        "metric": args.metric,
        "human_filter": bool(human_filter and scene["kind"] == "original"),
        "indices": indices,
        "candidates": results,
    }
    if args.scorer_vehicle != "pacifica":
        out["scorer_vehicle"] = args.scorer_vehicle
    text = json.dumps(out)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    else:
        sys.stdout.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
