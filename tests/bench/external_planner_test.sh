#!/usr/bin/env bash
# External planners over gRPC from the user's side: the NumPy
# constant-velocity server started by --planner-cmd gives the built-in
# planner's scene rows byte for byte (two-stage and closed loop), and a
# TorchScript scorer served from Python the built-in scorer's; a server
# that misbehaves makes planner failures with the reason, never a hang or
# a score; a planner that cannot be reached is refused before any work.
#   tests/bench/external_planner_test.sh GTRS_BENCH_BINARY SOURCE_DIR BUILD_PYTHON_DIR
set -euo pipefail
bench=$1
cd "$2"
export GTRS_PYTHON_DIR=$3 PYTHONPATH=$3 PYTHONDONTWRITEBYTECODE=1
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
common=(--suite scenarios/suites/default.json --jobs 2 --no-db --no-progress)
cv_cmd="/usr/bin/python3 python/examples/constant_velocity_planner.py"

for mode in two-stage closed-loop; do
  "$bench" run "${common[@]}" --limit 3 --mode "$mode" --planner constant-velocity --out "$scratch/cv-$mode" \
    >/dev/null
  "$bench" run "${common[@]}" --limit 3 --mode "$mode" --planner external --planner-cmd "$cv_cmd" \
    --out "$scratch/ext-$mode" >/dev/null
  cmp "$scratch/cv-$mode/scenes.csv" "$scratch/ext-$mode/scenes.csv" ||
    { echo "$mode: scene rows differ from the built-in planner's"; exit 1; }
  grep -q '"constant-velocity-numpy"' "$scratch/ext-$mode/manifest.json" ||
    { echo "$mode: the manifest lacks the server's name"; exit 1; }
done
# A TorchScript scorer served from Python picks as the built-in gtrs-dense
# does with the same file (its picks depend on the view, the status and
# each candidate): the same scene rows and plans.
ts=tests/fixtures/torchscript/mixing_scorer.pt
"$bench" run "${common[@]}" --limit 2 --planner gtrs-dense --checkpoint "$ts" --out "$scratch/ts" \
  >/dev/null
"$bench" run "${common[@]}" --limit 2 --planner external --out "$scratch/ext-ts" \
  --planner-cmd "/usr/bin/python3 python/examples/torchscript_scorer_planner.py --scorer $ts" >/dev/null
for f in scenes.csv plans.csv; do
  cmp "$scratch/ts/$f" "$scratch/ext-ts/$f" || { echo "torchscript: $f differs"; exit 1; }
done
[ "$(cut -d, -f3- "$scratch/ts/plans.csv" | sort -u | wc -l)" -gt 5 ] ||
  { echo "torchscript: the fixture picks too few distinct plans to test anything"; exit 1; }

# The server is stopped with the run.
sleep 1
# (/proc, not pgrep: procps may be missing on a fresh machine)
if grep -qs constant_velocity_planner.py /proc/[0-9]*/cmdline; then
  echo "the planner server outlived the run"
  exit 1
fi

# Misbehaving servers: every plan fails with the reason; the run finishes.
failures() {  # MODE EXPECTED-TEXT
  local mode=$1 want=$2
  timeout 300 "$bench" run "${common[@]}" --limit 1 --planner-budget-s 1 --planner external \
    --planner-cmd "/usr/bin/python3 tests/bench/misbehaving_planner.py $mode" \
    --out "$scratch/bad-$mode" >"$scratch/bad-$mode.log" 2>&1 ||
    { cat "$scratch/bad-$mode.log"; echo "$mode: the run did not finish"; exit 1; }
  local rows failed
  rows=$(tail -n +2 "$scratch/bad-$mode/scenes.csv" | wc -l)
  failed=$(tail -n +2 "$scratch/bad-$mode/scenes.csv" | awk -F, '$17 == 1' | grep -cF -- "$want" || true)
  [ "$rows" -gt 0 ] && [ "$failed" -eq "$rows" ] ||
    { head -3 "$scratch/bad-$mode/scenes.csv"; echo "$mode: $failed of $rows rows failed with '$want'"; exit 1; }
}
failures nan "is not finite"
failures shape "plan has 3 poses"
failures raise "this planner always fails"
failures slow "DEADLINE_EXCEEDED"
failures die "UNAVAILABLE"
failures garbage "UNIMPLEMENTED: No message returned"  # gRPC: a reply that does not parse

# Refused before any work, naming the flag (exit status 2).
refused() {  # EXPECTED-TEXT ARGS...
  local want=$1
  shift
  set +e
  timeout 120 "$bench" run "${common[@]}" --limit 1 --planner external "$@" --out "$scratch/refused" \
    >"$scratch/refused.log" 2>&1
  local rc=$?
  set -e
  [ "$rc" -eq 2 ] && grep -q -- "$want" "$scratch/refused.log" ||
    { cat "$scratch/refused.log"; echo "expected exit 2 and '$want', got $rc"; exit 1; }
  [ ! -e "$scratch/refused" ] || { echo "a refused run wrote its folder"; exit 1; }
}
refused "--endpoint: the planner's handshake at 127.0.0.1:9: UNAVAILABLE" --endpoint 127.0.0.1:9
refused "--planner-cmd: 'false' exited (status 1) before answering the handshake" --planner-cmd false
refused "speaks protocol version 2" \
  --planner-cmd "/usr/bin/python3 tests/bench/misbehaving_planner.py version"
refused "needs either --endpoint HOST:PORT or --planner-cmd COMMAND"
echo "external planners: byte-identical to the built-in planner; failures named; refusals named"
