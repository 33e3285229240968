#!/usr/bin/env bash
# The sanitizer and fuzzing pass: builds core, metrics, scenarios, planner
# and the torch-free and OpenCV-free readers of planner/gtrs and sim/render
# (dataset and checkpoint manifests, degradation specs) with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer into build-asan/, runs
# their unit tests, then each libFuzzer target of fuzz/ for FUZZ_SECONDS
# (default 30) from a seed corpus of the shipped files. The simulator,
# renderer and libtorch modules are left out (their libraries are not built
# with the sanitizers; see fuzz/README.md).
#   scripts/sanitize.sh            FUZZ_SECONDS=600 scripts/sanitize.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
seconds="${FUZZ_SECONDS:-30}"
CC=clang CXX=clang++ cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DGTRS_SANITIZE=ON -DGTRS_LIGHT_MODULES=ON -DGTRS_FUZZ=ON -DGTRS_BUILD_PERF=OFF >/dev/null
ninja -C build-asan -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
ctest --test-dir build-asan --output-on-failure -j "$(nproc)"

corpus=build-asan/fuzz-corpus
rm -rf "$corpus"
targets="scene_reader_fuzz npy_reader_fuzz json_reader_fuzz suite_reader_fuzz degrade_spec_fuzz
  dataset_shard_fuzz checkpoint_manifest_fuzz"
for target in $targets; do mkdir -p "$corpus/$target"; done
cp data/examples/grid_city/*.json tests/fixtures/parity/*.json tests/fixtures/parity/hand/*.json \
  "$corpus/scene_reader_fuzz/"
cp data/vocab/train_1024.npy "$corpus/npy_reader_fuzz/"
find data/models -name '*.json' -exec cp {} "$corpus/json_reader_fuzz/" \; 2>/dev/null || true
cp planner/gtrs/configs/*.json scenarios/corruptions/*.json "$corpus/json_reader_fuzz/"
cp scenarios/suites/*.json "$corpus/suite_reader_fuzz/"
# Degradation specs: the presets, the README's examples and every severity
# of the shipped corruption set, one spec per file.
i=0
for spec in synthetic heavy blind none "gauss:sigma=2,jpeg:quality=30,seed=1" \
  "fog:density=0.4:scale=64,dirt:count=3,seed=7" "color:brightness=-1,noise:sigma=0.1:shot=0.05"; do
  printf '%s' "$spec" >"$corpus/degrade_spec_fuzz/spec_$i"; i=$((i + 1))
done
grep -oE '"[a-z]+:[a-z0-9=.:,-]*"' scenarios/corruptions/standard.json | tr -d '"' | while read -r spec; do
  printf '%s' "$spec" >"$corpus/degrade_spec_fuzz/spec_$(printf '%s' "$spec" | sha1sum | cut -c1-12)"
done
build-asan/fuzz/make_shard_seed "$corpus/dataset_shard_fuzz"
# Every shipped manifest, one seed each (a generator's is a foreign format: a refusal to reach).
for manifest in data/models/*/checkpoint.json; do
  cp "$manifest" "$corpus/checkpoint_manifest_fuzz/$(basename "$(dirname "$manifest")").json"
done
for target in $targets; do
  log="build-asan/$target.log"
  status=0
  build-asan/fuzz/$target "$corpus/$target" -max_total_time="$seconds" -timeout=20 \
    -rss_limit_mb=4096 -max_len=1048576 -print_final_stats=1 >"$log" 2>&1 || status=$?
  runs=$(grep -o "stat::number_of_executed_units: [0-9]*" "$log" | grep -o "[0-9]*$" || echo 0)
  echo "fuzzed $target for ${seconds} s: ${runs} executions"
  if [ "$status" -ne 0 ]; then
    grep -E "ERROR|SUMMARY|deadly|Test unit written" "$log" || tail -20 "$log"
    exit "$status"
  fi
done
