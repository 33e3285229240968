#!/usr/bin/python3
"""Parity scenes from the harness's own exports: stage-1 scenes (a at t0, b
0.5 s before it) written by `gtrs-bench export-scenes`, with the GTRS
authors' 8192-trajectory vocabulary as candidates, copied into
tests/fixtures/parity/exported/ and listed in tests/fixtures/parity/cases.json
(every 8th candidate is scored by the oracle). Objects and lights keep
their 2 Hz states, as NAVSIM's logs have them.

    build/bench/gtrs-bench export-scenes --suite scenarios/suites/default.json --out /tmp/default
    build/bench/gtrs-bench export-scenes --suite scenarios/suites/bologna.json --out /tmp/bologna
    /usr/bin/python3 tools/make_parity_exported.py /tmp/default /tmp/bologna
    tools/make_parity_fixtures.sh NAVSIM_DIR NUPLAN_DIR
"""
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PARITY = os.path.join(ROOT, "tests", "fixtures", "parity")
OUT = os.path.join(PARITY, "exported")
VOCAB = "../../../../data/vocab/gtrs_8192.npy"  # relative to OUT
EVERY = 8

# Default: a signalised left turn, a dense queue, pedestrians, cyclists, a lane drop,
# an unprotected left; Bologna: signalised junctions in dense traffic, the
# roundabout, a priority junction, an ego standing in a queue (standstill).
DEFAULT = ["sig-left-east-north-01", "dense-queue-east-01", "pedestrians-left-01", "cyclists-town-east-01",
           "lane-drop-right-01", "unprotected-left-major-01"]
BOLOGNA = ["bologna-Pepoli_11_500", "bologna-Pepoli_10_88", "bologna-Costa_12_118", "bologna-Togliatti_3_603",
           "bologna-XXI_Aprile_1_337", "bologna-Audinot_10_20"]


def convert(src_dir, name, suffix):
    path = os.path.join(src_dir, f"{name}_{suffix}.json")
    with open(path) as f:
        scene = json.load(f)
    scene["candidates"] = {"interval": 0.1, "npy": VOCAB}
    # NAVSIM's metric cache holds objects and lights at 2 Hz (its logs' rate),
    # interpolated to 10 Hz when scored: keep the 2 Hz knots only, and the
    # light state holding at each of them.
    on_grid = lambda t: abs(t * 2 - round(t * 2)) < 1e-9
    objects = []
    for o in scene["objects"]:
        o["states"] = [st for st in o["states"] if on_grid(st["t"])]
        if len(o["states"]) >= 2 or (o["type"] == "static" and o["states"]):
            objects.append(o)
    scene["objects"] = objects
    for light in scene["traffic_lights"]:
        states = []
        for k in range(9):
            held = [st["state"] for st in light["states"] if st["t"] <= k * 0.5 + 1e-9]
            states.append({"t": k * 0.5, "state": held[-1] if held else "unknown"})
        light["states"] = states
    out_name = f"{name}_{suffix}.json"
    with open(os.path.join(OUT, out_name), "w") as f:
        json.dump(scene, f, separators=(",", ":"))
    return "exported/" + out_name


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    os.makedirs(OUT, exist_ok=True)
    cases_path = os.path.join(PARITY, "cases.json")
    with open(cases_path) as f:
        cases = [c for c in json.load(f) if not c["scene"].startswith("exported/")]
    for src_dir, names in ((sys.argv[1], DEFAULT), (sys.argv[2], BOLOGNA)):
        for name in names:
            scene = convert(src_dir, name, "a")
            prev = convert(src_dir, name, "b")
            cases.append({"name": "exported_" + name.replace("-", "_"), "scene": scene, "prev": prev,
                          "expected": f"oracle/exported_{name}_expected.json", "every": EVERY})
    with open(cases_path, "w") as f:
        f.write("[\n" + ",\n".join("  " + json.dumps(c) for c in cases) + "\n]\n")


if __name__ == "__main__":
    main()
