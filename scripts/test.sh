#!/usr/bin/env bash
# Installs what is missing, builds everything (library, CLI, tests,
# benchmarks) and runs every test, then the sanitizer and fuzzing pass
# (scripts/sanitize.sh: AddressSanitizer and UBSan on the modules without
# the simulator, renderer and libtorch, and 30 s per fuzz target).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j "$(nproc)"
bash scripts/sanitize.sh
