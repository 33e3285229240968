#!/usr/bin/env bash
# The main job: score the shipped example scene (8192 GTRS vocabulary
# candidates, EC from the scene 0.5 s earlier) and summarise the result.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh gtrs-bench
out=results/example
mkdir -p "$out"
scene=data/examples/grid_city/scene.json
prev=data/examples/grid_city/prev.json
start=$(date +%s.%N)
build/bench/gtrs-bench score "$scene" --prev "$prev" --threads "$(nproc)" --format csv --out "$out/scores.csv"
end=$(date +%s.%N)
build/bench/gtrs-bench score "$scene" --prev "$prev" --threads "$(nproc)" --format json --out "$out/scores.json"
awk -F, -v start="$start" -v end="$end" 'NR > 1 {
    n++; sum += $11; for (k = 2; k <= 10; k++) if ($k == 0) zero[k]++
    if ($11 > best) { best = $11; at = $1 }
  }
  END {
    split("index,nc,dac,ddc,tlc,ep,ttc,lk,hc,ec", name, ",")
    printf "scored %d candidates in %.2f s (including loading the scene)\n", n, end - start
    printf "mean EPDMS %.4f, best %.4f (candidate %d)\n", sum / n, best, at
    printf "candidates failing:"; for (k = 2; k <= 10; k++) printf " %s %d", name[k], zero[k]; printf "\n"
  }' "$out/scores.csv"
echo "per-candidate scores: $out/scores.csv and $out/scores.json"
