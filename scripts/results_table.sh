#!/usr/bin/env bash
# The results table: constant velocity, a random pick from V_L
# (data/vocab/train_8192.npy), GTRS-Dense (the shipped model,
# data/models/gtrs_dense, scoring V_L), PDM-Closed and the expert on the
# default suite, two-stage with reactive SUMO traffic, one row each (the
# combined two-stage sub-metrics and EPDMS); the runs stay in
# results/table_<planner>/. Then GTRS-Dense with blind views: its row, the
# EPDMS and sub-metric drops and the share of stage-1 picks that changed.
# Extra arguments go to every run.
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
# Vision dependence: GTRS-Dense again with blind views (every pixel mid
# grey, the `blind` degradation), its EPDMS drop and how many stage-1 picks
# changed.
build/bench/gtrs-bench run --suite scenarios/suites/default.json --planner gtrs-dense --mode two-stage \
  --degrade blind --jobs "$(nproc)" --no-progress \
  --out results/table_gtrs-dense_blind "$@" > results/table_gtrs-dense_blind.log
/usr/bin/env python3 - results/table_gtrs-dense results/table_gtrs-dense_blind <<'PY'
import csv, json, sys
clean, blind = sys.argv[1], sys.argv[2]
cols = ["nc", "dac", "ddc", "tlc", "ep", "ttc", "lk", "hc", "ec"]
s, b = (json.load(open(d + "/summary.json")) for d in (clean, blind))
print("%-20s " % "gtrs-dense (blind)" + " ".join("%6.3f" % b["combined"][k] for k in cols)
      + " %7.3f" % b["epdms"])
def picks(d):
    rows = list(csv.reader(open(d + "/plans.csv")))[1:]
    return {r[0]: r[1:] for r in rows if r[0].endswith("/a") or r[0].endswith("/b")}
pc, pb = picks(clean), picks(blind)
flips = sum(pc[t] != pb.get(t) for t in pc)
print("blind views: EPDMS %+.3f (%s), stage-1 picks changed in %d of %d scenes" % (
    b["epdms"] - s["epdms"],
    ", ".join("%s %+.3f" % (k, b["combined"][k] - s["combined"][k]) for k in cols if k != "ec"),
    flips, len(pc)))
PY
