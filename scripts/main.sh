#!/usr/bin/env bash
# The main job: run a planner (default PDM-Closed; e.g. `scripts/main.sh
# gtrs-dense` for the shipped GTRS-Dense model) on the default scenario
# suite with reactive SUMO traffic, two-stage (NAVSIM v2 pseudo-simulation),
# and print the table. Further arguments go to `gtrs-bench run` (e.g.
# --limit 5, --out DIR); for other modes or suites call
# build/bench/gtrs-bench run directly.
set -euo pipefail
cd "$(dirname "$0")/.."
planner=pdm-closed
if [ $# -gt 0 ] && [ "${1#-}" = "$1" ]; then planner=$1; shift; fi
bash scripts/build.sh gtrs-bench
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
build/bench/gtrs-bench run --suite scenarios/suites/default.json --planner "$planner" \
  --mode two-stage --jobs "$(nproc)" "$@"
