#!/usr/bin/env bash
# scripts/verify-results.sh (make PROFILE=full verify): a committed result is made again from
# its provenance (command line, inputs with their sha256) in a scratch root and diffed with the
# committed file. On a small project (tests/reference/grid's smooth fit and an optimised 3 x 3
# grid): the collect (its parts listed as inputs), the baseline and a cell replay to the same
# files, also when the command line names a binary outside the tree (this checkout's tool of
# that name runs); a committed number changed by hand is caught (exit 1, "differs"); an input
# changed since is refused ("changed") without running; a file without provenance is one error
# line, exit 2.
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
verify="$SUBLENS_ROOT/scripts/verify-results.sh"
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p project/results/mock
ln -sfn "$bin" project/bin
ln -sfn "$SUBLENS_ROOT/experiments" project/experiments
cp "$ref/pipeline.json" project/results/mock/pipeline.json
cd project || fail "no project folder"
bin/simulate --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 4 -q -o results/mock/data.fits \
  --truth results/mock/truth.json || fail "simulate"
bin/fit-smooth results/mock/data.fits --pipeline results/mock/pipeline.json -q -o results/mock/fit || fail "fit-smooth"
grid=(--cells-per-side 3 --half-extent 0.6 --cell-search optimise --polish-method bobyqa --polish-calls 300
      --optimise-screen-draws 20 --repolish-cells 2 -q -o results/mock/fit)
bin/grid-search results/mock/data.fits results/mock/fit/smooth.json --baseline "${grid[@]}" || fail "grid-search --baseline"
for k in 0 1 2 3 4 5 6 7 8; do
  bin/grid-search results/mock/data.fits results/mock/fit/smooth.json --cell $k "${grid[@]}" || fail "grid-search --cell $k"
done
bin/grid-search results/mock/data.fits results/mock/fit/smooth.json --collect "${grid[@]}" || fail "grid-search --collect"
cell=results/mock/fit/cells/4.json
# The collect names the parts it was made from, with their checksums.
/usr/bin/python3 - results/mock/fit/grid.json <<'PY' || fail "grid.json's provenance lacks its parts"
import json, sys
paths = [i["path"] for i in json.load(open(sys.argv[1]))["provenance"]["inputs"]]
assert "results/mock/fit/baseline.json" in paths and all(f"results/mock/fit/cells/{k}.json" in paths for k in range(9)), paths
PY
cd .. || exit 1

bash "$verify" -r project -w work0 -j 2 results/mock/fit/grid.json results/mock/fit/baseline.json > out0.txt 2>&1 ||
  { cat out0.txt; fail "replay of the grid and its baseline"; }
[[ $(grep -c "^same " out0.txt) -eq 2 ]] || { cat out0.txt; fail "the grid or its baseline did not replay the same"; }

bash "$verify" -r project -w work1 -j 1 -o report1.md "$cell" > out1.txt 2>&1 || { cat out1.txt; fail "replay of $cell"; }
grep -q "^same  *$cell" out1.txt || { cat out1.txt; fail "the replayed cell is not reported the same"; }
grep -q "| \`$cell\` | same |" report1.md || { cat report1.md; fail "the report lacks the cell's row"; }
[[ -f "work1/replays/1/$cell" ]] || fail "the replay did not write into its scratch root"

# A result made by binaries kept outside the tree names them by absolute path: the replay runs
# this checkout's tool of the same name.
mkdir -p project2 && cp -a project/results project2/ && ln -sfn "$bin" project2/bin &&
  ln -sfn "$SUBLENS_ROOT/experiments" project2/experiments
/usr/bin/python3 - "project2/$cell" <<'PY' || fail "editing the cell's command line"
import json, sys
d = json.load(open(sys.argv[1]))
d["provenance"]["command_line"] = d["provenance"]["command_line"].replace("bin/grid-search", "/nonexistent/bin-old/grid-search", 1)
assert d["provenance"]["command_line"].startswith("/nonexistent/")
json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
bash "$verify" -r project2 -w work5 -j 1 "$cell" > out5.txt 2>&1 || { cat out5.txt; fail "replay of a result made by binaries outside the tree"; }
grep -q "^same  *$cell" out5.txt || { cat out5.txt; fail "the outside-binary result did not replay the same"; }

# A committed number changed by hand: the replay differs.
/usr/bin/python3 - "project/$cell" <<'PY' || fail "editing the cell"
import json, sys
d = json.load(open(sys.argv[1]))
d["max_log_likelihood"] += 1.0
json.dump(d, open(sys.argv[1], "w"), indent=1)
PY
bash "$verify" -r project -w work2 -j 1 "$cell" > out2.txt 2>&1 && { cat out2.txt; fail "a changed result passed"; }
grep -q "^differs  *$cell" out2.txt || { cat out2.txt; fail "the changed result is not reported as differing"; }

# An input changed since the target was made: refused before running.
echo " " >> project/results/mock/fit/smooth.json
bash "$verify" -r project -w work3 -j 1 "$cell" > out3.txt 2>&1 && { cat out3.txt; fail "a changed input passed"; }
grep -q "^changed  *$cell  *input results/mock/fit/smooth.json changed since" out3.txt ||
  { cat out3.txt; fail "the changed input is not named"; }
[[ -f "work3/replays/1/$cell" ]] && fail "the target was replayed from a changed input"
[[ $(wc -l < out3.txt) -eq 1 ]] || { cat out3.txt; fail "with nothing runnable, more than the one verdict line"; }

# No provenance: one error line, exit 2.
echo '{"schema": "sublens/result"}' > project/results/mock/bare.json
bash "$verify" -r project -w work4 results/mock/bare.json > out4.txt 2>&1
status=$?
[[ $status -eq 2 ]] || { cat out4.txt; fail "a file without provenance gave exit $status, not 2"; }
grep -q "results/mock/bare.json: no readable provenance" out4.txt || { cat out4.txt; fail "unclear error"; }
echo "verify-results: ok"
