# scripts/compare-runs.py on the tiny DAG's reference results: a folder against itself agrees on
# every fit; a copy whose grid verdict, maximum and refine were changed reports those values and
# one verdict fewer in agreement; a smooth fit without its grid is "no grid yet" and its max ln L gap counted; a fit only one side has is "missing"; bad input is one line.
set -u
root="$SUBLENS_ROOT"
python="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*"; exit 1; }
ref="$root/tests/reference/dag/results"
script="$root/scripts/compare-runs.py"
"$python" "$script" a "$ref" b "$ref" -o same.md || fail "compare-runs on one folder twice failed"
fits=$(grep -c '^| p1/' same.md)
[[ $fits -eq 4 ]] || fail "expected the tiny DAG's 4 fits, got $fits"
grep -q "4 fits with a grid in both; the verdicts agree on 4 of them. The smooth fits. max ln L differ by 0.0 to 0.0 (median 0.0) over the 4 in both." same.md || fail "a folder does not agree with itself"
cp -r "$ref" copy
"$python" - copy/p1/m5e9/ebpl-parametric/grid.json <<'PY'
import json, sys
path = sys.argv[1]
grid = json.load(open(path))
grid["max"].update({"delta_log_likelihood": 3.25, "verdict": "none"})
json.dump(grid, open(path, "w"))
PY
rm -r copy/p1/smooth/decomposed-parametric
# A run in progress: a smooth fit whose grid is not made yet, 2.5 nats higher.
rm copy/p1/smooth/ebpl-parametric/grid.json
"$python" - copy/p1/smooth/ebpl-parametric/smooth.json <<'PY'
import json, sys
path = sys.argv[1]
smooth = json.load(open(path))
smooth["max_log_likelihood"] += 2.5
json.dump(smooth, open(path, "w"))
PY
"$python" "$script" ref "$ref" changed copy > changed.md || fail "compare-runs on the changed copy failed"
grep '^| p1/m5e9/ebpl-parametric ' changed.md | grep -q '| 3.2 (.*, none) |' || fail "the changed grid maximum is not shown"
grep '^| p1/smooth/decomposed-parametric ' changed.md | grep -q '| missing |' || fail "a fit one side lacks is not 'missing'"
grep '^| p1/smooth/ebpl-parametric ' changed.md | grep -q '| no grid yet |' || fail "a fit without its grid is not 'no grid yet'"
grep -q "2 fits with a grid in both; the verdicts agree on 1 of them. The smooth fits. max ln L differ by 0.0 to 2.5 (median 0.0) over the 3 in both." changed.md || fail "the verdict count is wrong: $(tail -n 1 changed.md)"
"$python" "$script" a "$ref" b nowhere 2>err.txt; code=$?
[[ $code -ne 0 ]] || fail "a missing folder was accepted"
grep -q "nowhere: not a folder" err.txt || fail "the error does not name the folder"
mkdir empty
"$python" "$script" a empty b empty 2>err.txt && fail "two folders without grids were accepted"
grep -q "no <projection>/<dataset>/<fit>/smooth.json or grid.json" err.txt || fail "the empty-folder error is unclear"
exit 0
