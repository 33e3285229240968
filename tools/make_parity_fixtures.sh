#!/bin/sh
# (Re)generates the expected files of tests/fixtures/parity/cases.json with
# the NAVSIM oracle (tools/navsim_oracle.py), i.e. NAVSIM's own scoring code.
#
#   tools/make_parity_fixtures.sh NAVSIM_DIR NUPLAN_DIR [CASE_NAME ...]
#
# NAVSIM_DIR: autonomousvision/navsim at 0a380a9063d7162ec93d0f51e9990ebac585f720
# NUPLAN_DIR: motional/nuplan-devkit at nuplan-devkit-v1.2 (ce3c323)
# Cases of other metric versions ("metric" in the case) need NAVSIM at
# their commit: NAVSIM_PRE151_DIR (8021f91, 359c7f7^) for
# navsim-v2-epdms-pre151 and NAVSIM_V11_DIR (tag v1.1) for navsim-v1-pdms;
# their cases are skipped, with a message, when the variable is unset.
# With case names, only those cases are regenerated. JOBS (default 2) is the
# oracle's --jobs; it runs under `nice -n 10`.
#
# A case is {"name", "scene", "prev" (or null), "expected"} with optional
# "every": K or "indices": [...], "scorer_vehicle": "scene" (PDMScorer gets the
# scene's ego.vehicle instead of NAVSIM's default Pacifica) and
# "human_filter": false; paths are relative to tests/fixtures/parity/ unless
# they start with "data/" (repository files); "metric" (default
# navsim-v2-epdms) picks the NAVSIM version.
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
    metric = c.get("metric", "navsim-v2-epdms")
    tree, commit = {"navsim-v2-epdms": ("NAVSIM_DIR", "0a380a9"),
                    "navsim-v2-epdms-pre151": ("NAVSIM_PRE151_DIR", "8021f91"),
                    "navsim-v1-pdms": ("NAVSIM_V11_DIR", "v1.1")}[metric]
    args += ["--metric", metric, "--navsim-commit", commit, "--out", res(c["expected"])]
    print(c["name"], tree, " ".join(shlex.quote(a) for a in args))
PY
status=0
while read -r name tree args; do
    eval "navsim=\${$tree:-}"
    if [ -z "$navsim" ]; then
        echo "== $name: skipped ($tree is not set)" >&2
        continue
    fi
    echo "== $name" >&2
    mkdir -p "$(dirname "$(eval "set -- $args"; while [ $# -gt 1 ]; do shift; done; echo "$1")")"
    if ! eval "nice -n 10 /usr/bin/python3 \"$ROOT/tools/navsim_oracle.py\" --navsim \"$navsim\" --nuplan \"$NUPLAN_DIR\" --jobs $JOBS $args"; then
        echo "make_parity_fixtures.sh: case $name failed" >&2
        status=1
    fi
done < "${TMPDIR:-/tmp}/parity_cases.$$"
rm -f "${TMPDIR:-/tmp}/parity_cases.$$"
exit $status
