"""Serve a Python planner to GTRS Bench over gRPC (gtrs_planner.proto).

    import numpy as np
    from gtrs_bench.planner_server import Planner, serve

    class Straight(Planner):
        name, version = "straight", "1"

        def plan(self, request):
            v = np.hypot(request.ego.vx, request.ego.vy)
            t = np.arange(1, 41) * 0.1
            return np.stack([v * t, 0 * t, 0 * t], axis=1)  # (40, 3): x, y, heading

    serve(Straight())

`gtrs-bench run --planner external --planner-cmd "python3 straight.py"`
starts it with GTRS_PLANNER_ADDRESS set, or run it yourself with
`--address HOST:PORT` and pass `--endpoint HOST:PORT`. `request` is a
gtrs_planner_pb2.PlanRequest (ego, history, route, objects, lights, map,
driving command; camera views when `needs_cameras`); `images(request)`
gives the views as NumPy arrays. plan() returns (40, 3) poses in the ego
frame at 0.1 s steps, or (poses, candidate_scores). An exception in plan()
is sent back as the call's error: that scene is a planner failure.
Needs Debian's python3-grpcio and python3-protobuf only.
"""

import argparse
import os
import signal
import threading
import traceback
from concurrent import futures

import grpc
import numpy as np

from . import gtrs_planner_pb2 as pb

PROTOCOL_VERSION = 1
SERVICE = "gtrs.planner.v1.Planner"


class Planner:
    """Subclass and override plan(); the class attributes are the handshake."""

    name = "python-planner"
    version = "0"
    needs_cameras = False
    needs_back_view = False
    needs_map = True
    drives_closed_loop = True

    def plan(self, request):
        raise NotImplementedError


def images(request):
    """The request's camera views as (H, W, 3) uint8 arrays: front, back (or None)."""

    def one(image):
        if not image.width:
            return None
        return np.frombuffer(image.rgb, dtype=np.uint8).reshape(image.height, image.width, 3)

    return one(request.cameras.front), one(request.cameras.back)


def _reply(result):
    scores = None
    if isinstance(result, tuple):
        result, scores = result
    poses = np.asarray(result, dtype=np.float64)
    if poses.ndim != 2 or poses.shape[1] != 3:
        raise ValueError(f"plan() must return (N, 3) poses, got shape {poses.shape}")
    reply = pb.PlanReply(interval=0.1)
    for x, y, heading in poses:
        reply.poses.add(x=x, y=y, heading=heading)
    if scores is not None:
        reply.candidate_scores.extend(float(s) for s in np.ravel(scores))
    return reply


def _method_handlers(planner):
    """{method name: handler} of the Planner service for `planner`."""

    def handshake(request, context):
        return pb.HandshakeReply(
            protocol_version=PROTOCOL_VERSION, name=planner.name, version=planner.version,
            needs_cameras=planner.needs_cameras, needs_back_view=planner.needs_back_view,
            needs_map=planner.needs_map, drives_closed_loop=planner.drives_closed_loop)

    def plan(request, context):
        try:
            return _reply(planner.plan(request))
        except Exception as e:  # the harness records it as this scene's planner failure
            where = traceback.extract_tb(e.__traceback__)[-1]
            context.abort(grpc.StatusCode.INTERNAL,
                          f"{type(e).__name__}: {e} (at {os.path.basename(where.filename)}:"
                          f"{where.lineno} in {where.name})")

    return {
        "Handshake": grpc.unary_unary_rpc_method_handler(
            handshake, request_deserializer=pb.HandshakeRequest.FromString,
            response_serializer=pb.HandshakeReply.SerializeToString),
        "Plan": grpc.unary_unary_rpc_method_handler(
            plan, request_deserializer=pb.PlanRequest.FromString,
            response_serializer=pb.PlanReply.SerializeToString),
    }


def serve(planner, address=None, threads=4):
    """Serves `planner` until SIGTERM or SIGINT. The address: `address`, else
    --address on the command line, else $GTRS_PLANNER_ADDRESS, else
    127.0.0.1:50051."""
    if address is None:
        ap = argparse.ArgumentParser(description=f"planner server: {planner.name}")
        ap.add_argument("--address", default=os.environ.get("GTRS_PLANNER_ADDRESS",
                                                            "127.0.0.1:50051"))
        address = ap.parse_known_args()[0].address
    server = grpc.server(futures.ThreadPoolExecutor(max_workers=threads))
    handler = grpc.method_handlers_generic_handler(SERVICE, _method_handlers(planner))
    server.add_generic_rpc_handlers((handler,))
    if server.add_insecure_port(address) == 0:
        raise SystemExit(f"planner server: cannot listen at {address}")
    server.start()
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.set())
    stop.wait()
    server.stop(grace=1).wait()
