#!/usr/bin/python3
"""A planner server that misbehaves on purpose, for the external-planner
test: MODE is nan (a NaN pose), shape (3 poses), raise (plan() throws),
slow (answers after 3 s), die (the process exits mid-call), garbage (bytes
that are no PlanReply), or version (handshakes protocol version 2)."""
import os
import sys
import time

import grpc
import numpy as np

sys.path.insert(0, os.environ["GTRS_PYTHON_DIR"])
from gtrs_bench import gtrs_planner_pb2 as pb  # noqa: E402
from gtrs_bench import planner_server  # noqa: E402

MODE = sys.argv[1]


class Misbehaving(planner_server.Planner):
    name = "misbehaving-" + MODE
    needs_map = False

    def plan(self, request):
        poses = np.zeros((40, 3))
        poses[:, 0] = np.arange(1, 41) * 0.1
        if MODE == "nan":
            poses[7, 1] = np.nan
        elif MODE == "shape":
            poses = poses[:3]
        elif MODE == "raise":
            raise RuntimeError("this planner always fails")
        elif MODE == "slow":
            time.sleep(3.0)
        elif MODE == "die":
            os._exit(3)
        return poses


if MODE == "garbage":
    # Plan answers with bytes that parse as no PlanReply (field number 0).
    methods = planner_server._method_handlers

    def garbage(planner):
        m = methods(planner)
        m["Plan"] = grpc.unary_unary_rpc_method_handler(
            lambda request, context: b"\x00\x00\xff\xff",
            request_deserializer=pb.PlanRequest.FromString, response_serializer=lambda raw: raw)
        return m

    planner_server._method_handlers = garbage
if MODE == "version":
    planner_server.PROTOCOL_VERSION = 2
planner_server.serve(Misbehaving())
