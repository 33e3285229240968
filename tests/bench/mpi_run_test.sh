#!/usr/bin/env bash
# run --mpi from the user's side: `mpirun -n 2` over the first scenarios of
# the default suite gives the same scenes.csv, plans.csv and summary.json,
# byte for byte, as one process; the run's refusals name the flag.
#   tests/bench/mpi_run_test.sh GTRS_BENCH_BINARY SOURCE_DIR
set -euo pipefail
bench=$1
cd "$2"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# OpenMPI refuses root without these; CI runs as root.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Two ranks on however many cores, and no single-copy transfers (containers
# often forbid the ptrace they need).
export OMPI_MCA_rmaps_base_oversubscribe=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
common=(run --suite scenarios/suites/default.json --planner pdm-closed --limit 6 --jobs 1
        --no-db --no-progress)

"$bench" "${common[@]}" --out "$scratch/one" >/dev/null
mpirun -n 2 "$bench" "${common[@]}" --mpi --out "$scratch/mpi" >"$scratch/mpi.log" 2>&1 ||
  { cat "$scratch/mpi.log"; exit 1; }
for f in scenes.csv plans.csv summary.json; do
  cmp "$scratch/one/$f" "$scratch/mpi/$f" || { echo "$f differs"; exit 1; }
done
grep -q '"merged_shards": 2' "$scratch/mpi/manifest.json" || { echo "no merged_shards"; exit 1; }
grep -q "MPI: 2 ranks; scenarios and wall seconds per rank:" "$scratch/mpi.log" || { cat "$scratch/mpi.log"; exit 1; }

# Refused before any work, with the flag named and exit status 2.
expect_refusal() {
  local want=$1
  shift
  set +e
  mpirun -n 2 "$bench" "${common[@]}" --mpi "$@" >"$scratch/refused.log" 2>&1
  local rc=$?
  set -e
  grep -q -- "$want" "$scratch/refused.log" || { cat "$scratch/refused.log"; exit 1; }
  [ "$rc" -ne 0 ] || { echo "exit status 0 for $*"; exit 1; }
}
expect_refusal "--mpi: spreads the suite over the ranks itself" --shard 0/2 --out "$scratch/x"
expect_refusal "--mpi: needs --out"
expect_refusal "--planner-budget-s: must be a positive number" --planner-budget-s 0 --out "$scratch/y"
[ ! -e "$scratch/y" ] || { echo "a refused run wrote its folder"; exit 1; }
echo "mpi run: byte-identical to one process; refusals named"
