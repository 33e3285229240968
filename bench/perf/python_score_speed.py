#!/usr/bin/python3
"""Scoring speed from Python: gtrs_bench.score on the shipped example scene
(8192 candidates), and, given NAVSIM's and nuPlan's source trees, NAVSIM's
own scorer (tools/navsim_oracle.py) on candidates of the same scene, as one
Markdown table of medians.

    PYTHONPATH=build/python bench/perf/python_score_speed.py [--repeats 5]
        [--navsim DIR --nuplan DIR [--navsim-every 256]]

DIR are checkouts of autonomousvision/navsim 0a380a9 and
motional/nuplan-devkit v1.2 (tools/navsim_oracle.py says what it needs).
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np

import gtrs_bench

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCENE = os.path.join(ROOT, "data/examples/grid_city/scene.json")
PREV = os.path.join(ROOT, "data/examples/grid_city/prev.json")


def median_s(f, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def navsim_ms_per_candidate(args):
    """NAVSIM's pdm_score per candidate, one job, as the oracle reports it."""
    cmd = [sys.executable, os.path.join(ROOT, "tools/navsim_oracle.py"), "--navsim", args.navsim,
           "--nuplan", args.nuplan, "--every", str(args.navsim_every), "--jobs", "1", SCENE,
           "--out", os.devnull]
    err = subprocess.run(cmd, check=True, capture_output=True, text=True).stderr
    m = re.search(r"(\d+) candidates in ([0-9.]+) s \((\d+) ms per candidate", err)
    if not m:
        raise SystemExit("python_score_speed: no timing in the oracle's output:\n" + err)
    return int(m.group(3)), int(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--navsim")
    ap.add_argument("--nuplan")
    ap.add_argument("--navsim-every", type=int, default=256)
    args = ap.parse_args()
    scene, prev = gtrs_bench.read_scene(SCENE), gtrs_bench.read_scene(PREV)
    cands = np.array(scene.candidates)
    n = len(cands)
    rows = []
    for threads in (1, 2):
        s = median_s(lambda: gtrs_bench.score(scene, cands, threads=threads), args.repeats)
        rows.append((f"score, {n} candidates, no EC", threads, s, n))
        s = median_s(lambda: gtrs_bench.score(scene, cands, prev, threads=threads), args.repeats)
        rows.append((f"score, {n} candidates, with EC (prev)", threads, s, n))
    one = cands[:1]
    calls = 200
    s = median_s(lambda: [gtrs_bench.score(scene, one) for _ in range(calls)], args.repeats) / calls
    rows.append(("score, 1 candidate per call", 1, s, 1))
    print("| what | threads | median | candidates/s |")
    print("| --- | --- | --- | --- |")
    for what, threads, s, count in rows:
        print(f"| {what} | {threads} | {1000 * s:.1f} ms | {count / s:,.0f} |")
    if args.navsim and args.nuplan:
        ms, count = navsim_ms_per_candidate(args)
        print(f"| NAVSIM's pdm_score (tools/navsim_oracle.py, {count} of the candidates) | 1 | "
              f"{ms} ms per candidate | {1000 / ms:,.1f} |")
        one_thread = next(s for what, t, s, _ in rows if t == 1 and "no EC" in what)
        print(f"\nPer core, no EC: {ms / 1000 / (one_thread / n):,.0f} times NAVSIM's speed")


if __name__ == "__main__":
    main()
