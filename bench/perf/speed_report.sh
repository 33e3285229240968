#!/usr/bin/env bash
# The README's speed figures in one run, as one Markdown table of medians:
# the CLI's start-up (`--help`, and `score` of the shipped example with its
# 8192 candidates on one thread, start-up included), scoring throughput on
# the sparse example and on the dense-map scene (epdms_benchmark), and
# suite wall times with PDM-Closed (the default suite two-stage and closed
# loop, the Bologna suite two-stage: without the cache of handover states,
# its first run into an empty cache and the second run from it; `--limit N`
# to shorten) and closed loop's real-time factor per job of the driving
# alone. Needs a Release build in build/.
#   bench/perf/speed_report.sh [REPEATS] [LIMIT]
set -euo pipefail
cd "$(dirname "$0")/../.."
repeats=${1:-5}
limit=${2:-0}
bin=build/bench/gtrs-bench
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

median() { sort -n | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
# Milliseconds of wall time of one run of the command (its output dropped).
wall_ms() {
  local start end
  start=$(date +%s%N)
  "$@" >/dev/null 2>&1
  end=$(date +%s%N)
  echo $(((end - start) / 1000000))
}
repeat_ms() { for _ in $(seq "$repeats"); do wall_ms "$@"; done | median; }

help_ms=$(repeat_ms "$bin" --help)
score_ms=$(repeat_ms "$bin" score data/examples/grid_city/scene.json --threads 1 \
  --out "$scratch/scores.csv")

# Candidates per second from Google Benchmark's counters (median of repeats).
bench_json="$scratch/epdms.json"
build/bench/perf/epdms_benchmark --benchmark_repetitions="$repeats" \
  --benchmark_filter='BM_Score(Dense)?Scene/threads:1/(slabs:1|ec:0)/' \
  --benchmark_format=json >"$bench_json" 2>/dev/null
rate() {
  local name="$1_median"
  [ "$repeats" -gt 1 ] || name="$1"  # one repetition has no aggregates
  { grep -A20 "\"name\": \"$name\"" "$bench_json" || true; } |
    grep -o '"items_per_second": [0-9.e+]*' | head -1 | awk '{printf "%.0f", $2}'
}
sparse=$(rate 'BM_ScoreScene/threads:1/ec:0/real_time')
dense=$(rate 'BM_ScoreDenseScene/threads:1/slabs:1/real_time')

# Seconds of wall time of one suite run: suite, mode, jobs, then cache flags.
suite_s() {
  local suite=$1 mode=$2 jobs=$3 start end
  shift 3
  start=$(date +%s%N)
  "$bin" run --suite "scenarios/suites/$suite.json" --planner pdm-closed --mode "$mode" \
    --jobs "$jobs" --limit "$limit" --no-db --no-progress --out "$scratch/$suite-$mode" \
    "$@" >/dev/null
  end=$(date +%s%N)
  awk -v ns=$((end - start)) 'BEGIN {printf "%.1f", ns / 1e9}'
}
cache="--cache-dir $scratch/cache"
no_cache=$(suite_s default two-stage 2 --no-cache)
first=$(suite_s default two-stage 2 $cache)
second=$(suite_s default two-stage 2 $cache)
second_one_job=$(suite_s default two-stage 1 $cache)
closed_first=$(suite_s default closed-loop 2 --cache-dir "$scratch/cache-closed")
closed_second=$(suite_s default closed-loop 2 --cache-dir "$scratch/cache-closed")
driven=$(grep -o '"driven_real_time_factor": [0-9.e+]*' "$scratch/default-closed-loop/timing.json" |
  awk '{printf "%.0f", $2}')
whole=$(grep -o '"real_time_factor": [0-9.e+]*' "$scratch/default-closed-loop/timing.json" |
  awk '{printf "%.0f", $2}')
bologna_first=$(suite_s bologna two-stage 2 $cache)
bologna_second=$(suite_s bologna two-stage 2 $cache)
scope="default suite"
[ "$limit" -gt 0 ] && scope="default suite, first $limit scenarios"

cat <<TABLE
| what | median |
| --- | --- |
| \`gtrs-bench --help\` | ${help_ms} ms |
| \`gtrs-bench score\` of the example, 8192 candidates, 1 thread, start-up included | ${score_ms} ms |
| scoring, sparse example (SUMO polygons), 1 thread | ${sparse} candidates/s |
| scoring, dense-map scene (200-vertex polygons), 1 thread | ${dense} candidates/s |
| ${scope}, PDM-Closed, two-stage, 2 jobs, \`--no-cache\` (one run) | ${no_cache} s |
| the same, first run into an empty cache | ${first} s |
| the same, second run (states from the cache) | ${second} s |
| the same, second run, 1 job | ${second_one_job} s |
| ${scope}, PDM-Closed, closed loop, 2 jobs, first run / second run | ${closed_first} s / ${closed_second} s |
| closed loop, real-time factor per job, second run: whole / driving alone | ${whole}x / ${driven}x |
| Bologna suite, PDM-Closed, two-stage, 2 jobs, first run / second run | ${bologna_first} s / ${bologna_second} s |
TABLE
echo "($repeats repeats; $(nproc) cores; $(date -u +%Y-%m-%d))"
