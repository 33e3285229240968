#!/usr/bin/env bash
# A GTRS Bench run as a Slurm job array: N shards, then one merge job that
# starts when every shard has succeeded. Submit from the project root on a
# shared file system:
#   SHARDS=8 PLANNER=gtrs-dense bash docs/distributed/slurm_array.sh
set -euo pipefail
SHARDS=${SHARDS:-8}
PLANNER=${PLANNER:-pdm-closed}
SUITE=${SUITE:-scenarios/suites/default.json}
OUT=${OUT:-results/shards/${PLANNER}}
CPUS=${CPUS:-4}
mkdir -p "$OUT"
array=$(sbatch --parsable --array=0-$((SHARDS - 1)) --cpus-per-task="$CPUS" \
  --job-name="gtrs-${PLANNER}" --output="$OUT/slurm_%a.log" --wrap \
  "build/bench/gtrs-bench run --suite $SUITE --planner $PLANNER --jobs $CPUS --no-progress \
     --no-db --shard \${SLURM_ARRAY_TASK_ID}/$SHARDS --out $OUT/shard_\${SLURM_ARRAY_TASK_ID}")
folders=$(for ((i = 0; i < SHARDS; ++i)); do printf '%s ' "$OUT/shard_$i"; done)
sbatch --dependency=afterok:"$array" --job-name="gtrs-${PLANNER}-merge" \
  --output="$OUT/merge.log" --wrap "build/bench/gtrs-bench merge $folders --out $OUT/merged"
