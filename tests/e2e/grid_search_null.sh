#!/usr/bin/env bash
# grid-search on the small configuration (tests/reference/grid) without a subhalo in the data:
#  b. fitted with the lens type that made the data, no cell's Delta L reaches 5 (the paper's
#     "no detection"), and refine --only-if-above 5 records why it skipped;
#  c. running the baseline, every cell (--cell K) and --collect as separate processes gives the
#     same grid.json numbers as one whole run with the same seed (a 2 x 2 grid, 8 live points).
# Slice sampling throughout: with so few live points the auto (hybrid) method's uniform draws
# at times took ~50x the calls (a 20-live-point refine: 285 000 calls for 577 iterations).
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$py" -c 'import json' || exit 77

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 4 -q -o smooth.fits --truth truth.json \
  || fail "simulate"
"$bin/fit-smooth" smooth.fits --pipeline "$ref/pipeline.json" --threads 1 -q -o fit || fail "fit-smooth"
"$bin/grid-search" smooth.fits fit/smooth.json --cells-per-side 3 --half-extent 1.5 --live-points 20 \
  --baseline-live-points 20 --slices 3 --sampler-method slice --threads 1 -q -o grid || fail "grid-search"
"$py" - <<'PY' || fail "no subhalo: max Delta L < 5"
import json
g = json.load(open("grid/grid.json"))
dl = [c["delta_log_likelihood"] for c in g["cells"]]
print("Delta L per cell", [round(v, 2) for v in dl])
assert len(dl) == 9 and max(dl) < 5 and g["max"]["verdict"] == "none", g["max"]
PY
"$bin/refine" smooth.fits grid/grid.json --only-if-above 5 -q -o refine || fail "refine --only-if-above"
"$py" -c '
import json; r = json.load(open("refine/refine.json"))
assert r["skipped"] and "not above 5" in r["reason"], r' || fail "refine did not record its skip"
[[ ! -e refine/refine_search.json ]] || fail "a skipped refine ran its search"
# The refine's lens priors are centred on its start cell's maximum, read from the grid's cells/:
# a grid.json away from its cells is refused in one line naming the missing file, no output made.
mkdir -p elsewhere && cp grid/grid.json elsewhere/grid.json
# refused_refine GRID OUT PATTERN WHAT: refine on GRID must fail with a one-line error matching
# PATTERN and leave no OUT folder.
refused_refine() {
  "$bin/refine" smooth.fits "$1" --live-points 20 -q -o "$2" 2>err.txt && fail "a refine $4 ran"
  grep -q "$3" err.txt || fail "unclear error: $(cat err.txt)"
  [[ ! -e "$2" ]] || fail "a refused refine left its output folder"
}
refused_refine elsewhere/grid.json refine_elsewhere \
  "elsewhere/cells/[0-9]*.json: the refine's start cell result is missing" "without its grid's cells/"
# Its positions threshold comes from the grid's baseline.json: a grid beside its cells/ but
# without it is refused the same way (and --positions none needs no baseline).
mkdir -p nobaseline && cp grid/grid.json nobaseline/grid.json && cp -r grid/cells nobaseline/cells
refused_refine nobaseline/grid.json refine_nobaseline \
  "nobaseline/baseline.json: the grid's baseline result (for the positions threshold) is missing" \
  "without its grid's baseline.json"
# ... and a baseline.json of another model, or one made again after the collect, is refused too.
"$py" -c '
import json; b = json.load(open("grid/baseline.json"))
b["model"]["mass"][0]["einstein_radius"] = {"uniform": [0.5, 1.5]}
json.dump(b, open("nobaseline/baseline.json", "w"))' || fail "altered baseline.json"
refused_refine nobaseline/grid.json refine_nobaseline \
  "nobaseline/baseline.json\[model\]: the baseline's model is not the grid's macro model" "with another model's baseline.json"
cp grid/baseline.json nobaseline/baseline.json && echo " " >> nobaseline/baseline.json
refused_refine nobaseline/grid.json refine_nobaseline \
  "nobaseline/baseline.json: the baseline was made again after the grid was collected" \
  "with a baseline.json made after the collect"
# A refine's Delta L is against the better of the grid's baseline and the baseline polished
# from the refine's own lens with its subhalo dropped: given a grid whose baseline fell 30 nats
# short, the refine on data without a subhalo still finds no subhalo worth 5, while against
# that baseline alone it reads some 30 more. (The altered grid sits beside the grid's cells/,
# which the refine reads for its start cell's lens.)
"$py" -c '
import json; g = json.load(open("grid/grid.json"))
g["baseline"]["max_log_likelihood"] -= 30
for c in g["cells"]: c["delta_log_likelihood"] += 30
g["max"]["delta_log_likelihood"] += 30
json.dump(g, open("grid/grid_short_baseline.json", "w"))' || fail "grid_short_baseline.json"
"$bin/refine" smooth.fits grid/grid_short_baseline.json --live-points 20 --slices 3 --sampler-method slice \
  --polish-calls 300 --threads 1 -q -o refine_short || fail "refine on a grid with a short baseline"
"$py" - <<'PY' || fail "the refine's baseline from its own lens"
import json
r, g = json.load(open("refine_short/refine.json")), json.load(open("grid/grid_short_baseline.json"))
assert any("/cells/" in i["path"] for i in r["provenance"]["inputs"]), r["provenance"]["inputs"]  # the start cell read
assert r["start"]["macro_priors"] == "centred on the start cell's maximum", r["start"]
b = r["baseline"]
print("refine Delta L", round(r["delta_log_likelihood"], 2), "against the grid's baseline",
      round(r["delta_log_likelihood_grid_baseline"], 2), "from the refine's lens", b["from_refine"])
assert b["grid_max_log_likelihood"] == g["baseline"]["max_log_likelihood"]
assert b["max_log_likelihood"] == max(b["grid_max_log_likelihood"], b["from_refine"]["max_log_likelihood"])
assert b["from_refine"]["max_log_likelihood"] >= b["from_refine"]["start_log_likelihood"]
assert 0 < b["from_refine"]["calls"] <= 300 + 1
assert abs(r["max_log_likelihood"] - b["max_log_likelihood"] - r["delta_log_likelihood"]) < 1e-9
assert r["delta_log_likelihood_grid_baseline"] > 25, r["delta_log_likelihood_grid_baseline"]
assert r["delta_log_likelihood"] < 5, r["delta_log_likelihood"]
PY

# c. parts vs whole.
small=(--cells-per-side 2 --half-extent 1.0 --live-points 8 --baseline-live-points 8 --slices 3 --sampler-method slice --threads 1 -q --seed 7)
"$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" -o whole || fail "whole run"
"$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" --baseline -o parts || fail "--baseline"
for k in 3 1 0 2; do
  "$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" --cell $k -o parts || fail "--cell $k"
done
[[ ! -e parts/grid.json ]] || fail "grid.json written before --collect"
"$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" --cell 4 -o parts 2>err.txt && fail "--cell 4 of 4 accepted"
grep -q "cell index out of range" err.txt || fail "--cell 4: $(cat err.txt)"
"$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" --collect -o parts || fail "--collect"
"$py" - <<'PY' || fail "parts differ from the whole run"
import json
a, b = (json.load(open(f"{d}/grid.json")) for d in ("whole", "parts"))
assert a["baseline"] == b["baseline"], (a["baseline"], b["baseline"])
assert a["max"] == b["max"], (a["max"], b["max"])
assert len(a["cells"]) == len(b["cells"]) == 4
for x, y in zip(a["cells"], b["cells"]):
    for key in ("index", "bounds", "max_log_likelihood", "delta_log_likelihood", "log_evidence",
                "delta_log_evidence", "best", "posterior", "calls"):
        assert x[key] == y[key], (x["index"], key, x[key], y[key])
# The cells are separate searches: their seeds (and so their results) differ.
assert len({c["max_log_likelihood"] for c in a["cells"]}) == 4
PY
# --collect with a cell missing names it.
rm parts/cells/2.json
"$bin/grid-search" smooth.fits fit/smooth.json "${small[@]}" --collect -o parts 2>err.txt && fail "--collect with a missing cell"
grep -q "2.json" err.txt || fail "missing cell not named: $(cat err.txt)"
exit 0
