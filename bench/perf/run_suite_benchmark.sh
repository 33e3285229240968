#!/usr/bin/env bash
# Suite-run speed: the default suite with PDM-Closed, two-stage (scenes per
# second) and closed-loop (real-time factor), on 1 and 2 jobs, with the
# share of time in SUMO, the planner and the metrics (from gtrs-bench's
# timing line and each run's timing.json).
#   bench/perf/run_suite_benchmark.sh [SUITE]
set -euo pipefail
cd "$(dirname "$0")/../.."
suite=${1:-scenarios/suites/default.json}
for mode in two-stage closed-loop; do
  for jobs in 1 2; do
    out=results/benchmark_${mode}_jobs${jobs}
    line=$(build/bench/gtrs-bench run --suite "$suite" --planner pdm-closed --mode "$mode" --jobs "$jobs" \
             --out "$out" --no-progress | grep '^time:')
    echo "$mode, $jobs job(s): ${line#time: }"
  done
done
