#!/usr/bin/env bash
# grid-search + refine on a small fast configuration (tests/reference/grid: 50 x 50 pixels of
# 0.08", SIE + shear + Sersic source, five free macro parameters, a 3 x 3 grid of 1" cells):
#  a. a 1e10 Msun nfw_m200 subhalo on the arc, fitted with the lens type that made the data:
#     the best cell is the one holding the truth, a detection, and refine's 99% interval holds
#     the true log10 m200 and position;
#  second-subhalo search (paper §5.2.2): with the refined subhalo kept in the model, the grid's
#     baseline already holds the first subhalo's likelihood gain and the second grid finds no
#     further subhalo (the data hold only one).
# Slice sampling throughout: with so few live points the auto (hybrid) method's uniform draws
# at times took ~50x the calls (a 20-live-point refine: 285 000 calls for 577 iterations).
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$py" -c 'import json' || exit 77
grid_args=(--cells-per-side 3 --half-extent 1.5 --live-points 20 --baseline-live-points 20 --slices 3 --sampler-method slice --threads 1 -q)

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --subhalo-m200 1e10 --subhalo-centre 1.0 0.05 \
  --seed 3 -q -o sub.fits --truth truth.json || fail "simulate"
"$bin/fit-smooth" sub.fits --pipeline "$ref/pipeline.json" --threads 1 -q -o fit || fail "fit-smooth"
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" -o grid || fail "grid-search"
"$py" - <<'PY' || fail "grid.json: the truth's cell"
import json
g = json.load(open("grid/grid.json"))
assert g["schema"] == "sublens/grid" and g["subhalo_name"] == "subhalo" and g["first_subhalo"] is None
x, y = 1.0, 0.05
inside = [c["index"] for c in g["cells"] if c["bounds"][0] <= x < c["bounds"][1] and c["bounds"][2] <= y < c["bounds"][3]]
assert inside == [5], inside
best = g["max"]
print("max Delta L", best["delta_log_likelihood"], "cell", best["cell"], best["best"])
assert best["cell"] == 5 and best["verdict"] == "detection", best
assert abs(best["best"]["x"] - x) < 0.2 and abs(best["best"]["y"] - y) < 0.2, best
# Cells far from the subhalo (the left column) gain little next to it.
left = [c["delta_log_likelihood"] for c in g["cells"] if c["column"] == 0]
assert max(left) < 0.1 * best["delta_log_likelihood"], left
PY
# A cell killed mid-search resumes from its last checkpoint (--checkpoint-seconds) and ends
# with the same result as the uninterrupted run.
mkdir -p resumed
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell 5 --checkpoint-seconds 0.05 -o resumed &
cell_pid=$!
for _ in $(seq 1 400); do [[ -e resumed/cells/5.checkpoint ]] && break; kill -0 $cell_pid 2>/dev/null || break; sleep 0.02; done
kill -KILL $cell_pid 2>/dev/null; wait $cell_pid 2>/dev/null
[[ -e resumed/cells/5.checkpoint ]] || fail "the cell wrote no checkpoint before it ended"
[[ -e resumed/cells/5.json ]] && fail "the cell finished before it was killed: nothing resumed"
loud_args=()
for a in "${grid_args[@]}"; do [[ $a == -q ]] || loud_args+=("$a"); done
"$bin/grid-search" sub.fits fit/smooth.json "${loud_args[@]}" --cell 5 -o resumed 2> resumed.err ||
  { cat resumed.err; fail "the resumed cell"; }
grep -q "resuming from resumed/cells/5.checkpoint" resumed.err || { cat resumed.err; fail "the cell did not resume"; }
"$bin/compare" resumed/cells/5.json grid/cells/5.json > resumed.txt 2>&1 ||
  { cat resumed.txt; fail "the resumed cell differs from the uninterrupted one"; }
# A cell run again on the same inputs reuses its finished search, content untouched, and dates
# it anew: a make rule whose prerequisite was merely touched (a settings file checked out again)
# then sees the cell up to date instead of rerunning it and its collect on every invocation.
touch -d '1 hour ago' grid/cells/5.json
cp grid/cells/5.json cell5-before.json
touch fit/smooth.json
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell 5 -o grid || fail "the cell run again"
cmp -s cell5-before.json grid/cells/5.json || fail "the reused cell was rewritten"
[[ grid/cells/5.json -nt fit/smooth.json ]] || fail "the reused cell kept its old time"
# --prior-passing sets the floors of the macro priors passed from the smooth fit (here a
# relative 0.25 on the Einstein radius, 0.25 x 1.01 against the smooth pipeline's 0.03);
# cells made under other priors are refused at the collect, naming the cell.
cat > pp.json <<'JSON'
{"schema": "sublens/prior-passing", "version": 1, "sigma_multiple": 3,
 "floors": {"*.e1": 0.2, "*.e2": 0.2, "lens.einstein_radius": {"relative": 0.25}}}
JSON
mkdir -p wide
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --prior-passing pp.json --baseline -o wide ||
  fail "grid-search --prior-passing --baseline"
"$py" - <<'PY' || fail "--prior-passing did not set the macro priors"
import json
wide = json.load(open("wide/baseline.json"))["model"]["mass"][0]
narrow = json.load(open("grid/baseline.json"))["model"]["mass"][0]
smooth = json.load(open("fit/smooth.json"))["posterior"]
median = smooth["lens.einstein_radius"]["median"]
assert abs(wide["einstein_radius"]["gaussian"][1] - 0.25 * median) < 1e-12, wide["einstein_radius"]
assert narrow["einstein_radius"]["gaussian"][1] < 0.1, narrow["einstein_radius"]
assert wide["e1"]["gaussian"][1] == 0.2 and wide["e1"]["limits"] == narrow["e1"]["limits"], wide["e1"]
PY
cp grid/cells/*.json wide/cells/ 2>/dev/null || { mkdir -p wide/cells && cp grid/cells/*.json wide/cells/; }
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --prior-passing pp.json --collect -o wide 2> wide.err &&
  fail "cells of other macro priors were collected"
grep -qF "wide/cells/0.json[model]: the cell's model is not this grid's" wide.err ||
  fail "unclear refusal of cells with other priors: $(cat wide.err)"
[[ -e wide/grid.json ]] && fail "a refused collect wrote grid.json"
# The mesh noise re-seeds a pixelised source's KMeans mesh: a parametric grid is refused with one
# line naming the baseline's source, and nothing is written (the pixelised case:
# grid_mesh_noise.sh).
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --mesh-noise 2 -o grid 2> noise.err &&
  fail "--mesh-noise on a parametric grid succeeded"
grep -q "grid/baseline.json.*model.source.*brightness" noise.err || { cat noise.err; fail "unclear --mesh-noise refusal"; }
[[ -e grid/mesh_noise.json ]] && fail "a refused --mesh-noise wrote mesh_noise.json"
# Collecting with a polish budget polishes the baseline again from the best cells' macro models
# (the subhalo dropped): never below the baseline search's maximum, and a real subhalo's gain
# survives it (the macro model alone cannot reach the cell's maximum).
# recollect DIR ABOVE: re-collect the grid's parts copied into DIR with a 300-call repolish of
# the baseline from up to 2 best cells whose Delta L exceeds ABOVE (and the macro models).
recollect() {
  "$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --collect --polish-calls 300 --repolish-cells 2 \
    --repolish-above "$2" -o "$1"
}
# Collecting cells under another grid (here another half-extent) or from another smooth result
# is refused with the cell, its box or its smooth.json named, and no grid.json is written.
cp -r grid grid_other
rm -f grid_other/grid.json grid_other/grid.fits
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]/1.5/1.2}" --collect -o grid_other 2> other.err &&
  fail "cells of another half-extent were collected"
grep -qF "grid_other/cells/0.json[model.mass[subhalo].centre]: the cell's box is not this grid's cell 0" other.err ||
  fail "unclear refusal of another grid's cells: $(cat other.err)"
cp fit/smooth.json other-smooth.json
"$py" -c 'import json, sys; p = sys.argv[1]; s = json.load(open(p)); s["max_log_likelihood"] += 1; json.dump(s, open(p, "w"))' other-smooth.json
mkdir -p other-fit && mv other-smooth.json other-fit/smooth.json
"$bin/grid-search" sub.fits other-fit/smooth.json "${grid_args[@]}" --collect -o grid_other 2> other.err &&
  fail "cells of another smooth result were collected"
grep -qF "the cell was fitted to another smooth result" other.err || fail "unclear refusal of another smooth's cells: $(cat other.err)"
[[ ! -e grid_other/grid.json ]] || fail "a refused collect wrote grid.json"
# A cell whose sampler stalled (termination "stalled": sampler max_calls_per_new_point) is
# flagged in grid.json and named on stderr; the others are not.
cp -r grid grid_stalled
"$py" -c 'import json, sys; p = sys.argv[1]; c = json.load(open(p)); c["termination"] = "stalled"; json.dump(c, open(p, "w"))' \
  grid_stalled/cells/1.json
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --collect -q -o grid_stalled 2> stalled.err ||
  fail "grid-search --collect with a stalled cell"
grep -qF "grid-search: warning: the search of cell 1 stalled" stalled.err || fail "no warning of the stalled cell: $(cat stalled.err)"
"$py" -c 'import json, sys; g = json.load(open(sys.argv[1])); assert g["stalled_cells"] == [1], g.get("stalled_cells"); \
assert [k for k, c in enumerate(g["cells"]) if c.get("stalled")] == [1]' grid_stalled/grid.json || fail "grid.json does not flag the stalled cell"
"$py" -c 'import json, sys; g = json.load(open(sys.argv[1])); assert "stalled_cells" not in g' grid/grid.json ||
  fail "a grid without a stalled cell has stalled_cells"
cp -r grid grid_repolish
recollect grid_repolish 0 || fail "grid-search --collect with the baseline repolish"
"$py" - <<'PY' || fail "grid.json: the repolished baseline"
import json
g0, g = (json.load(open(p + "/grid.json")) for p in ("grid", "grid_repolish"))
b = g["baseline"]
print("baseline", b["search_max_log_likelihood"], "->", b["max_log_likelihood"],
      [(r["from_cell"], r["start_log_likelihood"], r["max_log_likelihood"], r["calls"]) for r in b["repolished"]])
assert b["search_max_log_likelihood"] == g0["baseline"]["max_log_likelihood"]
assert b["max_log_likelihood"] >= b["search_max_log_likelihood"]
best_cells = [r for r in b["repolished"] if r["reason"] == "best cell"]
assert best_cells[0]["from_cell"] == 5 and 1 <= len(best_cells) <= 2, b["repolished"]
# Each cell's macro model alone (subhalo dropped) is evaluated; the best of them is polished
# when it beats the baseline, so no cell's macro model ends above the final baseline.
for c in g["cells"]:
    assert abs(c["delta_log_likelihood_macro"] - (c["macro_log_likelihood"] - b["max_log_likelihood"])) < 1e-6, c
assert max(c["macro_log_likelihood"] for c in g["cells"]) <= b["max_log_likelihood"] + 1e-9
for r in b["repolished"]:
    if r["reason"] != "best cell":
        assert r["reason"] == "macro model above the baseline", r
        assert abs(r["start_log_likelihood"] - g["cells"][r["from_cell"]]["macro_log_likelihood"]) < 1e-6, r
for r in b["repolished"]:
    assert r["max_log_likelihood"] >= r["start_log_likelihood"] and r["calls"] <= 301
    assert "subhalo.m200" not in r["max_likelihood"] and "lens.einstein_radius" in r["max_likelihood"]
assert b["max_log_likelihood"] == max([b["search_max_log_likelihood"]] + [r["max_log_likelihood"] for r in b["repolished"]])
dl = g["max"]["delta_log_likelihood"]
assert g["max"]["cell"] == 5 and g["max"]["verdict"] == "detection", g["max"]
assert abs(dl - (g0["max"]["delta_log_likelihood"] - (b["max_log_likelihood"] - b["search_max_log_likelihood"]))) < 1e-6
PY
# A baseline search that stopped short (its maximum lowered by 40 nats by hand): the cells'
# macro models beat it, the collect polishes from the best of them, and the far cells' Delta L
# comes back within 5 nats of the unshortened grid's instead of carrying the 40-nat shortfall.
cp -r grid grid_short
"$py" - <<'PY' || fail "lowering the baseline's maximum"
import json
b = json.load(open("grid_short/baseline.json"))
b["max_log_likelihood"] -= 40.0
json.dump(b, open("grid_short/baseline.json", "w"))
PY
recollect grid_short 1e9 || fail "grid-search --collect with a short baseline"
"$py" - <<'PY' || fail "grid.json: the short baseline repolished from the macro models"
import json
g0, g = (json.load(open(p + "/grid.json")) for p in ("grid", "grid_short"))
b = g["baseline"]
print("short baseline", b["search_max_log_likelihood"], "->", b["max_log_likelihood"],
      [(r["from_cell"], r["reason"], r["start_log_likelihood"], r["max_log_likelihood"]) for r in b["repolished"]])
assert b["search_max_log_likelihood"] == g0["baseline"]["max_log_likelihood"] - 40.0
assert b["repolished"] and all(r["reason"] == "macro model above the baseline" for r in b["repolished"])
assert b["max_log_likelihood"] >= max(c["macro_log_likelihood"] for c in g["cells"])
assert b["max_log_likelihood"] > g0["baseline"]["max_log_likelihood"] - 5.0, b
left = [c["delta_log_likelihood"] for c in g["cells"] if c["column"] == 0]
left0 = [c["delta_log_likelihood"] for c in g0["cells"] if c["column"] == 0]
assert max(left) < max(left0) + 5.0 and g["max"]["cell"] == 5, (left, left0, g["max"])
PY
# The other side: a cell whose own search stopped short (the truth's cell 5 and a far cell 0
# lowered by 40 nats by hand) is polished again from the best baseline point with its own
# subhalo (--repolish-cells-from-baseline, 1500 calls: 300 left the truth's cell 23 nats short): both come back within 5 nats of the unshortened
# grid, the truth's cell is again the detection, and no cell ends below its own maximum.
cp -r grid grid_cell_short
"$py" - <<'PY' || fail "lowering two cells' maxima"
import json
for k in (0, 5):
    path = f"grid_cell_short/cells/{k}.json"
    c = json.load(open(path))
    c["max_log_likelihood"] -= 40.0
    json.dump(c, open(path, "w"))
PY
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --collect --polish-calls 300 --repolish-cells 2 \
  --repolish-above 0 --repolish-cells-from-baseline 1500 -o grid_cell_short || fail "grid-search --collect --repolish-cells-from-baseline"
"$py" - <<'PY' || fail "grid.json: the short cells repolished from the baseline"
import json
g0, g = (json.load(open(p + "/grid.json")) for p in ("grid_repolish", "grid_cell_short"))
for c0, c in zip(g0["cells"], g["cells"]):
    f = c["from_baseline"]
    print("cell", c["index"], round(c0["max_log_likelihood"], 2), "own", round(f["own_max_log_likelihood"], 2),
          "from baseline", round(f["start_log_likelihood"], 2), "->", round(f["max_log_likelihood"], 2), f["kept"])
    assert f["max_log_likelihood"] >= f["start_log_likelihood"] and f["calls"] <= 1501, f
    assert c["max_log_likelihood"] == max(f["own_max_log_likelihood"], f["max_log_likelihood"]), c
    assert f["kept"] == (f["max_log_likelihood"] > f["own_max_log_likelihood"]), f
    assert "subhalo.m200" in f["max_likelihood"] and "lens.einstein_radius" in f["max_likelihood"], f
    if c["index"] in (0, 5):
        assert f["kept"] and c["max_log_likelihood"] > c0["max_log_likelihood"] - 5.0, (c0["max_log_likelihood"], c)
assert g["max"]["cell"] == 5 and g["max"]["verdict"] == "detection", g["max"]
PY
# --cell-search optimise (no sampler; BOBYQA from the smooth maximum, the subhalo at each
# cell's centre): the same verdict and cell; its maxima are at least the sampled cells' (20 live
# points, no polish) less a nat; no evidence. 400 calls a start left the centre cell 117 nats
# short of the sampled one (a start far from its basin): 1500 reach every cell. Each cell first
# screens 200 subhaloes drawn from its priors (the default).
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell-search optimise --polish-method bobyqa \
  --polish-calls 1500 -o grid_optimise || fail "grid-search --cell-search optimise"
"$py" - <<'PY' || fail "grid.json: the optimised cells"
import json
g0, g = (json.load(open(p + "/grid.json")) for p in ("grid", "grid_optimise"))
print("optimised: max Delta L", g["max"]["delta_log_likelihood"], "cell", g["max"]["cell"], "calls",
      [c["calls"] for c in g["cells"]], "; sampled", g0["max"]["delta_log_likelihood"])
assert g["max"]["cell"] == 5 and g["max"]["verdict"] == "detection", g["max"]
assert abs(g["max"]["best"]["x"] - 1.0) < 0.2 and abs(g["max"]["best"]["y"] - 0.05) < 0.2, g["max"]
assert g["baseline"]["max_log_likelihood"] >= g0["baseline"]["max_log_likelihood"] - 1.0
for a, b in zip(g["cells"], g0["cells"]):
    assert a["max_log_likelihood"] >= b["max_log_likelihood"] - 1.0, (a["index"], a["max_log_likelihood"], b["max_log_likelihood"])
    assert a["delta_log_evidence"] is None and 0 < a["calls"] <= 3 * (1500 + 1) + 203  # 200 screening draws, the 3 starts and their start ln L
assert g["baseline"]["log_evidence"] is None
PY
# --optimise-macro-step: the macro model's first steps are that many unit-cube widths (the
# subhalo's keep theirs); the baseline and the detection cell are found as before.
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell-search optimise --polish-method bobyqa \
  --polish-calls 1500 --optimise-macro-step 0.05 --baseline -o grid_step || fail "grid-search --optimise-macro-step (baseline)"
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell-search optimise --polish-method bobyqa \
  --polish-calls 1500 --optimise-macro-step 0.05 --cell 5 -o grid_step || fail "grid-search --optimise-macro-step"
"$py" - <<'PY' || fail "the optimised cell with --optimise-macro-step"
import json
cell, base = json.load(open("grid_step/cells/5.json")), json.load(open("grid_step/baseline.json"))
default = json.load(open("grid_optimise/cells/5.json"))
steps = cell["sampler"]["requested_start_steps"]
macro = [k for k in cell["parameters"] if not k.startswith("subhalo.")]
assert macro and all(steps[k] == 0.05 for k in macro), steps
assert steps["subhalo.centre_x"] == 0.25 and steps["subhalo.m200"] == 0.1, steps
assert all(base["sampler"]["requested_start_steps"][k] == 0.05 for k in macro), base["sampler"]
assert "requested_start_steps" not in default["sampler"] or all(k.startswith("subhalo.") for k in default["sampler"]["requested_start_steps"])
delta = cell["max_log_likelihood"] - base["max_log_likelihood"]
print("macro step 0.05: cell 5 Delta L", round(delta, 1))
assert delta > 10, delta
PY
# --optimise-polish-starts 1: one polish, from the best of the screened draws and the three
# centre starts; it finds the detection cell's maximum as the three polishes did (to 1 nat).
"$bin/grid-search" sub.fits fit/smooth.json "${grid_args[@]}" --cell-search optimise --polish-method bobyqa \
  --polish-calls 1500 --optimise-polish-starts 1 --cell 5 -o grid_one_start || fail "grid-search --optimise-polish-starts"
"$py" - <<'PY' || fail "the optimised cell with --optimise-polish-starts 1"
import json
one, three = (json.load(open(p + "/cells/5.json")) for p in ("grid_one_start", "grid_optimise"))
assert one["sampler"]["requested_polish_starts"] == 1 and len(one["optimisation"]["runs"]) == 1, one["optimisation"]
assert len(three["optimisation"]["runs"]) == 3
assert 0 < one["calls"] <= 1500 + 1 + 203, one["calls"]
assert one["max_log_likelihood"] >= three["max_log_likelihood"] - 1.0, (one["max_log_likelihood"], three["max_log_likelihood"])
PY
"$bin/refine" sub.fits grid/grid.json --truth truth.json --live-points 40 --slices 5 --sampler-method slice \
  --threads 1 -q -o refine || fail "refine"
"$py" - <<'PY' || fail "refine.json: the truth inside the 99% intervals"
import json
r = json.load(open("refine/refine.json"))
t = r["truth"]
print("refine log10 m200", r["posterior"]["subhalo.log10_m200"], "bias", t["mass_bias_factor"])
assert t["subhalo"] and t["name"] == "subhalo" and t["log10_m200"] == 10.0
assert t["log10_m200_inside_99"], r["posterior"]["subhalo.log10_m200"]
assert all(t["inside_99"].values()), t
assert 0.8 < t["mass_bias_factor"] < 1.25, t
# The positions threshold from the grid's baseline: two or more images of its source's
# brightest point at the grid's baseline maximum, the 0.2" floor, the baseline read as an
# input, the search fitted with those positions, and the refine's own best lens inside the
# threshold.
p = r["positions"]
assert len(p["images"]) >= 2 and p["threshold"] == 0.2 and p["max_separation_at_fit"] < 1e-5, p
assert p["from"].endswith("grid/baseline.json") and p["baseline_point"] == "the grid's baseline maximum", p
assert p["grid_baseline_maximum_passes"] is True, p
assert 0 <= p["max_separation_at_refine"] <= p["threshold"], p
assert "rejections_partial" not in p, p
# Delta ln Z sets the refine's constrained evidence against the unconstrained baseline's: said.
assert r["delta_log_evidence"] is not None and "positions threshold" in r["delta_log_evidence_terms"], r
assert any(i["path"].endswith("grid/baseline.json") for i in r["provenance"]["inputs"]), r["provenance"]["inputs"]
s = json.load(open("refine/refine_search.json"))
assert [s["likelihood"]["positions"][k] for k in ("x", "y")] == [[i[k] for i in p["images"]] for k in ("x", "y")], s["likelihood"]
# refine.json carries the whole search for a second-subhalo grid.
assert r["search"]["model"]["mass"][-1]["name"] == "subhalo"
assert "lens.einstein_radius" in r["search"]["posterior"] and "subhalo.m200" in r["search"]["posterior"]
PY
# A refine run again reuses its finished search, but only with the search's samples (Fig. 7 is
# drawn from them): a folder holding the result JSON alone (a fresh clone of committed
# results) reruns the search and writes them.
samples_before=$(stat -c %Y.%i refine/refine_search.samples.fits) || fail "refine wrote no samples"
sleep 1
"$bin/refine" sub.fits grid/grid.json --truth truth.json --live-points 40 --slices 5 --sampler-method slice \
  --threads 1 -q -o refine || fail "refine again"
[[ "$(stat -c %Y.%i refine/refine_search.samples.fits)" == "$samples_before" ]] ||
  fail "a refine run again did not reuse its finished search"
mkdir -p refine_json_only && cp refine/refine_search.json refine_json_only/
"$bin/refine" sub.fits grid/grid.json --truth truth.json --live-points 40 --slices 5 --sampler-method slice \
  --threads 1 -q -o refine_json_only || fail "refine over a result JSON without its samples"
[[ -f refine_json_only/refine_search.samples.fits ]] ||
  fail "a refine search without its samples was reused: no samples for Fig. 7"
"$py" - <<'PY' || fail "the rerun search differs from the first run (same inputs and seed)"
import json
a, b = (json.load(open(f"{d}/refine_search.json")) for d in ("refine", "refine_json_only"))
for r in (a, b):
    r.pop("provenance"), r.pop("wall_s")
assert a == b
PY
# A refine killed mid-search resumes and reports the whole run's positions rejections (the
# checkpoint carries the count; before, a resumed search counted only its last session's):
# the same result, rejection count included, as the uninterrupted refine's.
refine_args=(--truth truth.json --live-points 40 --slices 5 --sampler-method slice --threads 1 -q)
mkdir -p refine_resumed
"$bin/refine" sub.fits grid/grid.json "${refine_args[@]}" --checkpoint-seconds 0.05 -o refine_resumed &
refine_pid=$!
checkpoint() { compgen -G "refine_resumed/refine_search*.checkpoint" > /dev/null; }
for _ in $(seq 1 400); do checkpoint && break; kill -0 $refine_pid 2>/dev/null || break; sleep 0.02; done
sleep 0.3
kill -KILL $refine_pid 2>/dev/null; wait $refine_pid 2>/dev/null
checkpoint || fail "the refine wrote no checkpoint before it ended"
[[ -e refine_resumed/refine.json ]] && fail "the refine finished before it was killed: nothing resumed"
"$bin/refine" sub.fits grid/grid.json "${refine_args[@]}" -o refine_resumed || fail "the resumed refine"
"$py" - <<'PY' || fail "the resumed refine's result and rejection count"
import json
a, b = (json.load(open(f"{d}/refine.json")) for d in ("refine", "refine_resumed"))
print("positions rejections: uninterrupted", a["positions"]["rejections"], "resumed", b["positions"]["rejections"])
assert a["positions"]["rejections"] > 0, a["positions"]
assert b["positions"]["rejections"] == a["positions"]["rejections"], (a["positions"], b["positions"])
sa, sb = (json.load(open(f"{d}/refine_search.json")) for d in ("refine", "refine_resumed"))
assert sb["log_evidence"] == sa["log_evidence"] and sb["calls"] == sa["calls"], (sa["log_evidence"], sb["log_evidence"])
assert "rejection_counts_partial" not in sb
PY
# --from-cell K: the refine starts from cell K's best subhalo, not the grid's maximum; from a
# cell next to the detection its position prior (sd 0.5") still reaches the true subhalo.
from_cell=$("$py" -c '
import json; g = json.load(open("grid/grid.json")); m = g["max"]
print(next(c["index"] for c in g["cells"] if abs(c["column"] - m["column"]) + abs(c["row"] - m["row"]) == 1))')
"$bin/refine" sub.fits grid/grid.json --from-cell "$from_cell" --truth truth.json --live-points 40 --slices 5 \
  --sampler-method slice --threads 1 -q -o refine_from_cell || fail "refine --from-cell"
FROM_CELL="$from_cell" "$py" - <<'PY' || fail "refine --from-cell: the start and the recovered subhalo"
import json, os
k = int(os.environ["FROM_CELL"])
r, g = json.load(open("refine_from_cell/refine.json")), json.load(open("grid/grid.json"))
cell = g["cells"][k]
assert k != g["max"]["cell"] and r["start"]["from_cell"] == k, (k, r["start"])
assert (r["start"]["x"], r["start"]["y"]) == (cell["best"]["x"], cell["best"]["y"]), (r["start"], cell["best"])
t = r["truth"]
print("refine from cell", k, "log10 m200", r["posterior"]["subhalo.log10_m200"]["median"], "distance", t["distance"])
assert t["log10_m200_inside_99"] and t["distance"] < 0.2, t
PY

# Second-subhalo search: the first subhalo in the model and in the baseline.
"$bin/grid-search" sub.fits fit/smooth.json --with-subhalo refine/refine.json "${grid_args[@]}" -o grid2 \
  || fail "grid-search --with-subhalo"
"$py" - <<'PY' || fail "second-subhalo grid"
import json
g1, g2, r = (json.load(open(p)) for p in ("grid/grid.json", "grid2/grid.json", "refine/refine.json"))
assert g2["subhalo_name"] == "subhalo_2" and g2["first_subhalo"]["refine"] == "refine/refine.json"
names = [m.get("name") for m in g2["macro_model"]["mass"]]
assert names == ["lens", "shear", "subhalo"], names
first = g2["macro_model"]["mass"][2]
assert "gaussian" in first["m200"] and abs(first["centre"][0]["gaussian"][0] - r["posterior"]["subhalo.centre_x"]["median"]) < 1e-12
# The baseline (smooth + first subhalo) recovers the first grid's gain ...
gain = g2["baseline"]["max_log_likelihood"] - g1["baseline"]["max_log_likelihood"]
print("second baseline gain", gain, "of", r["delta_log_likelihood"], "; second grid max Delta L",
      g2["max"]["delta_log_likelihood"], "cell", g2["max"]["cell"], g2["max"]["best"])
assert gain > 0.95 * r["delta_log_likelihood"], gain
# ... and no second subhalo is found.
assert g2["max"]["verdict"] != "detection", g2["max"]
assert g2["max"]["delta_log_likelihood"] < 0.01 * g1["max"]["delta_log_likelihood"], g2["max"]
PY
exit 0
