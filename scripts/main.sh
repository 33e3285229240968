#!/usr/bin/env bash
# The main job: run PDM-Closed on the default scenario suite with reactive
# SUMO traffic, two-stage (NAVSIM v2 pseudo-simulation), and print the table.
# Extra arguments go to `gtrs-bench run` (e.g. --limit 5, --out DIR); for
# other planners, modes or suites call build/bench/gtrs-bench run directly.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh gtrs-bench
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
build/bench/gtrs-bench run --suite scenarios/suites/default.json --planner pdm-closed \
  --mode two-stage --jobs "$(nproc)" "$@"
