#!/bin/sh
# (Re)generates the expected files of tests/fixtures/parity/cases.json with
# the NAVSIM oracle (tools/navsim_oracle.py), i.e. NAVSIM's own scoring code.
#
#   tools/make_parity_fixtures.sh NAVSIM_DIR NUPLAN_DIR [CASE_NAME ...]
#
# NAVSIM_DIR: autonomousvision/navsim at 0a380a9063d7162ec93d0f51e9990ebac585f720
# NUPLAN_DIR: motional/nuplan-devkit at nuplan-devkit-v1.2 (ce3c323)
# With case names, only those cases are regenerated. JOBS (default 2) is the
# oracle's --jobs; it runs under `nice -n 10`.
#
# A case is {"name", "scene", "prev" (or null), "expected"} with optional
# "every": K or "indices": [...], "scorer_vehicle": "scene" (PDMScorer gets the
# scene's ego.vehicle instead of NAVSIM's default Pacifica) and
# "human_filter": false; paths are relative to tests/fixtures/parity/ unless
# they start with "data/" (repository files).
set -eu
if [ $# -lt 2 ]; then
    echo "usage: $0 NAVSIM_DIR NUPLAN_DIR [CASE_NAME ...]" >&2
    exit 2
fi
NAVSIM_DIR=$1
NUPLAN_DIR=$2
shift 2
ROOT=$(cd "$(dirname "$0")/.." && pwd)
FIX="$ROOT/tests/fixtures/parity"
JOBS=${JOBS:-2}

/usr/bin/python3 - "$ROOT" "$FIX" "$@" <<'PY' > "${TMPDIR:-/tmp}/parity_cases.$$"
import json, os, shlex, sys
root, fix, names = sys.argv[1], sys.argv[2], sys.argv[3:]
cases = json.load(open(os.path.join(fix, "cases.json")))
known = {c["name"] for c in cases}
for n in names:
    if n not in known:
        sys.exit(f"make_parity_fixtures.sh: no case named {n!r} in cases.json")
res = lambda p: os.path.join(root, p) if p.startswith("data/") else os.path.join(fix, p)
for c in cases:
    if names and c["name"] not in names:
        continue
    args = [res(c["scene"])]
    if c.get("prev"):
        args += ["--prev", res(c["prev"])]
    if c.get("indices") is not None:
        args += ["--indices", ",".join(str(i) for i in c["indices"])]
    elif c.get("every"):
        args += ["--every", str(c["every"])]
    if c.get("scorer_vehicle"):
        args += ["--scorer-vehicle", c["scorer_vehicle"]]
    if c.get("human_filter") is False:
        args += ["--no-human-filter"]
    args += ["--out", res(c["expected"])]
    print(c["name"], " ".join(shlex.quote(a) for a in args))
PY
status=0
while read -r name args; do
    echo "== $name" >&2
    mkdir -p "$(dirname "$(eval "set -- $args"; while [ $# -gt 1 ]; do shift; done; echo "$1")")"
    if ! eval "nice -n 10 /usr/bin/python3 \"$ROOT/tools/navsim_oracle.py\" --navsim \"$NAVSIM_DIR\" --nuplan \"$NUPLAN_DIR\" --jobs $JOBS $args"; then
        echo "make_parity_fixtures.sh: case $name failed" >&2
        status=1
    fi
done < "${TMPDIR:-/tmp}/parity_cases.$$"
rm -f "${TMPDIR:-/tmp}/parity_cases.$$"
exit $status
