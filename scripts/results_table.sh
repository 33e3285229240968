#!/usr/bin/env bash
# The results table: constant velocity, a random pick from V_L
# (data/vocab/train_8192.npy), GTRS-Dense (the shipped model,
# data/models/gtrs_dense, scoring V_L), PDM-Closed and the expert on the
# default suite, two-stage with reactive SUMO traffic, one row each (the
# combined two-stage sub-metrics and EPDMS); the runs stay in
# results/table_<planner>/. Extra arguments go to every run.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh gtrs-bench
export SUMO_HOME=${SUMO_HOME:-/usr/share/sumo}
printf '%-20s %6s %6s %6s %6s %6s %6s %6s %6s %6s %7s\n' planner NC DAC DDC TLC EP TTC LK HC EC EPDMS
for p in constant-velocity random-vocab gtrs-dense pdm-closed expert; do
  build/bench/gtrs-bench run --suite scenarios/suites/default.json --planner "$p" --mode two-stage \
    --jobs "$(nproc)" --no-progress \
    --out "results/table_$p" "$@" > "results/table_$p.log"
  /usr/bin/env python3 - "$p" "results/table_$p/summary.json" <<'PY'
import json, sys
name, path = sys.argv[1], sys.argv[2]
s = json.load(open(path))
c = s["combined"]
cols = ["nc", "dac", "ddc", "tlc", "ep", "ttc", "lk", "hc", "ec"]
print("%-20s " % name + " ".join("%6.3f" % c[k] for k in cols) + " %7.3f" % s["epdms"])
PY
done
