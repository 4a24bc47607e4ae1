#!/usr/bin/env bash
# The whole experiment DAG (experiments/reproduce.mk) in its tiny profile
# (experiments/profiles/tiny.mk) through the real tools, run by make, and its results diffed
# with bin/compare against tests/reference/dag/ within tests/reference/dag/tolerances.json.
# Also checks what the DAG promises: every step records its time, a second make has nothing
# to do, a changed settings file reruns exactly its downstream steps, and the comparison
# fails on a real change. About 2-3 minutes on one core.
set -euo pipefail
root="${SUBLENS_ROOT:?run through scripts/run-tests.sh}"
bin="${SUBLENS_BIN:-$root/bin}"
ref="$root/tests/reference/dag"
work="$PWD"
results="$work/results"
fail() { echo "dag_tiny: $*" >&2; exit 1; }

# make is run at the repository root (the recipes name bin/, scripts/, experiments/); the
# results go to this scratch folder. The tools were built by `make test` already: order-only
# tool dependencies keep this run from relinking them.
dag() {
  env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make --no-print-directory -C "$root" PROFILE=tiny RESULTS="$results" \
    TOOL_DEPENDENCY=order-only "$@"
}

start=$SECONDS
dag -j1 experiments >"$work/make.log" 2>&1 || { tail -30 "$work/make.log"; fail "make PROFILE=tiny experiments failed"; }
echo "dag_tiny: DAG ran in $((SECONDS - start)) s"

# Every DAG output the reference covers exists and matches within the stated tolerances.
mapfile -t files < <(cd "$ref/results" && find . -name '*.json' | sort)
((${#files[@]} >= 10)) || fail "expected at least 10 reference files under $ref/results, found ${#files[@]}"
for file in "${files[@]}"; do
  [[ -f "$results/$file" ]] || fail "missing output $file"
  if ! "$bin/compare" "$results/$file" "$ref/results/$file" --tolerances "$ref/tolerances.json" -q >"$work/compare.out" 2>&1; then
    cat "$work/compare.out"; fail "$file differs from tests/reference/dag/results/$file"
  fi
done
echo "dag_tiny: ${#files[@]} outputs match the reference"

# The report and the figures exist, and every tool step recorded its wall time and memory.
for file in report.md claims.md timings.md figures/fig1_kappa_profiles.png figures/fig4_flowchart.png; do
  [[ -s "$results/$file" ]] || fail "missing $file"
done
# The report, the timings and the claims tables end with their provenance (the commit and
# command line), the report's once (the timings' line is not copied into it).
grep -q '^Made by `tools/report/timings.py` at commit `[0-9a-f]\{12\}\(-dirty\)\?`: `timings.py ' "$results/timings.md" ||
  fail "timings.md lacks its provenance line"
grep -q '^Made by `compare` [0-9.]* at commit `[0-9a-f]\{12\}\(-dirty\)\?`: `bin/compare --claims ' "$results/claims.md" &&
  grep -q '^% Made by `compare` ' "$results/claims.tex" || fail "claims.md or claims.tex lacks its provenance line"
[[ $(grep -c '^Made by `tools/report/' "$results/report.md") == 1 ]] &&
  grep -q '^Made by `tools/report/make_report.py` at commit ' "$results/report.md" || fail "report.md's provenance line"
# The paper's multi-panel figures of the profile's fits (both parametric: Figs A1-A4), in the report.
for file in figA1_delta_l_ebpl-parametric figA2_corner_ebpl-parametric figA3_delta_l_decomposed-parametric \
    figA4_corner_decomposed-parametric; do
  [[ -s "$results/figures/$file.png" ]] || fail "missing figures/$file.png"
  grep -qF "](figures/$file.png)" "$results/report.md" || fail "report.md does not show figures/$file.png"
done
# The residual figure of Figs 5 and 10 is made for the pixelised fits only; named for a parametric one,
# the rule runs here on the tiny fits.
dag 'PAPER_RESIDUAL_FIGURES=ebpl-parametric=fig5' "$results/figures/fig5_residuals_ebpl-parametric.png" >"$work/fig5.log" 2>&1 \
  || { tail -5 "$work/fig5.log"; fail "the Fig. 5 rule failed"; }
[[ -s "$results/figures/fig5_residuals_ebpl-parametric.png" ]] || fail "missing figures/fig5_residuals_ebpl-parametric.png"
for fit in "$results"/p1/*/*-parametric/ "$results"/p1/*/*-pixelised/; do
  [[ -d "$fit" ]] || continue
  for file in smooth.json baseline.json grid.json refine.json fig5_residuals.png fig6_delta_l.png fig7_corner.png; do
    [[ -s "$fit$file" ]] || fail "missing ${fit#$results/}$file"
  done
  for file in smooth.json baseline.json grid.json refine.json cells/0.json cells/8.json; do
    grep -qE '^wall_s=[0-9.]+ max_rss_kb=[0-9]+ exit=0 (cpu_user_s=[0-9.]+ cpu_sys_s=[0-9.]+ )?cmd=' "$fit$file.time" || fail "no timing record for ${fit#$results/}$file"
  done
done
fits=$(find "$results/p1" -mindepth 2 -maxdepth 2 -type d \( -name '*-parametric' -o -name '*-pixelised' \) | wc -l)
# A dataset's shared first search ran once and its chains copied it.
for first in "$results"/p1/*/first-search/source_parametric.json; do
  [[ -s "$first" ]] || fail "missing the shared first search ${first#$results/}"
done
for fit in "$results"/p1/*/*-parametric/; do
  first="$(dirname "$fit")/first-search/source_parametric.json"
  "$PYTHON" -c 'import json, sys; a, b = (json.load(open(f)) for f in sys.argv[1:]); sys.exit(a["max_log_likelihood"] != b["max_log_likelihood"] or a["calls"] != b["calls"])' \
    "$first" "${fit}source_parametric.json" || fail "${fit#$results/} did not take the shared first search"
done
grep -q "grid-search cell | $((9 * fits)) |" "$results/timings.md" || fail "timings.md does not count the 9 cells of each of the $fits grids"
# With GNU time every step records its CPU time too (the cost on a shared machine).
if [[ -x /usr/bin/time ]]; then
  grep -q "grid-search cell | $((9 * fits)) | .* | [0-9.]* ($((9 * fits))) |" "$results/timings.md" \
    || fail "timings.md lacks the CPU time of the cells"
fi
grep -qE "^\| C1 .*\| (reproduced|not reproduced|not run) \|" "$results/report.md" || fail "report.md has no claims table"
# make budget projects the DAG's CPU from the measured steps: every kind of this profile's
# DAG is measured (the tiny run made them all), and the total is the sum of its rows.
dag budget >"$work/budget.log" 2>&1 || { tail -5 "$work/budget.log"; fail "make budget failed"; }
grep -q "^| grid cell ebpl-parametric | 18 | 18 |" "$results/budget.md" || fail "budget.md does not count the 2 x 9 eBPL cells"
grep -q "not measured" "$results/budget.md" && fail "budget.md has unmeasured steps after a complete run"
"$PYTHON" - "$results/budget.md" <<'PY' || fail "budget.md's projected total is not the sum of its rows"
import re, sys
text = open(sys.argv[1]).read()
text = text[text.index("## Projected CPU"):]
text = text[:text.index("## Where")] if "## Where" in text else text
total = float(re.search(r"Projected total: ([0-9.]+) CPU s", text).group(1))
rows = [float(m.group(1)) for m in re.finditer(r"^\| [^|]+ \| \d+ \| \d+ \| [0-9.]+ \| ([0-9.]+) \|", text, re.M)]
sys.exit(not rows or abs(sum(rows) - total) > 0.5 * len(rows) + 1)
PY
# ... and where its nested searches' time goes: the eBPL refines' row restates their live
# points, information, iterations and calls (medians over the two datasets' refine searches).
"$PYTHON" - "$results/budget.md" "$results"/p1/*/ebpl-parametric/refine_search.json <<'PY' \
  || fail "budget.md's nested-search table does not restate the refine searches' results"
import json, re, statistics, sys
text, results = open(sys.argv[1]).read(), [json.load(open(f)) for f in sys.argv[2:]]
row = re.search(r"^\| refine_search \(ebpl-parametric\) \| (\d+) \| (.*) \|$", text, re.M)
assert row and int(row.group(1)) == len(results) == 2, "no refine_search (ebpl-parametric) row of 2 results"
cells = [c.strip() for c in row.group(2).split("|")]
live, dim, information, iterations, per_kh, slices, per_iteration, per_slice, calls = cells[:9]
median = lambda f: statistics.median(f(r) for r in results)
assert float(live) == median(lambda r: r["sampler"]["live_points"]) and float(dim) == median(lambda r: len(r["parameters"]))
assert abs(float(information) - median(lambda r: r["information"])) < 0.051
assert abs(float(iterations) - median(lambda r: r["iterations"])) <= 0.5
assert abs(float(per_kh) - median(lambda r: r["iterations"] / (r["sampler"]["live_points"] * r["information"]))) < 0.006
assert abs(float(per_iteration) - median(lambda r: r["calls"] / r["iterations"])) < 0.051
assert abs(float(calls) - median(lambda r: r["calls"])) <= 0.5
assert re.search(r"^\| grid cell \(ebpl-parametric\) \| 18 \|", text, re.M), "no row of the 18 sampled eBPL cells"
PY
# The report's comparison sections read results/comparison/ when it is there (§4.4: a decomposed
# fit redone with the stellar MGE, results/comparison/stellar-mge/run.sh; §4.5: the DAG's grid beside its cells
# collected with one start, results/comparison/cell-repolish/P/D/F/one-start/, and a re-collect
# of run.sh). Stand-ins made from this DAG's results with known edits: Psi 1.07 and max Delta lnL
# 123.4 in cell (1, 2) for the first; the true subhalo's cell 3 nats lower with one start, and
# one cell 0.25 off in the re-collect, for the second.
"$PYTHON" - "$results" <<'PY' || fail "could not make the comparison stand-ins"
import json, os, shutil, sys
results = sys.argv[1]
def load(path): return json.load(open(path))
def save(document, path):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    json.dump(document, open(path, "w"))
source = os.path.join(results, "p1/m5e9/decomposed-parametric")
target = os.path.join(results, "comparison/stellar-mge/p1/m5e9/decomposed-parametric")
smooth = load(os.path.join(source, "smooth.json"))
smooth["posterior"]["stars.mass_to_light"]["median"] = 1.07
save(smooth, os.path.join(target, "smooth.json"))
grid = load(os.path.join(source, "grid.json"))
grid["max"].update({"delta_log_likelihood": 123.4, "column": 1, "row": 2})
save(grid, os.path.join(target, "grid.json"))
shutil.copy(os.path.join(source, "refine.json"), target)
grid = load(os.path.join(results, "p1/m5e9/ebpl-parametric/grid.json"))
x, y = next(m for m in load(os.path.join(results, "p1/m5e9/truth.json"))["model"]["mass"] if m.get("name") == "subhalo")["centre"]
cell = next(c for c in grid["cells"] if c["bounds"][0] <= x < c["bounds"][1] and c["bounds"][2] <= y < c["bounds"][3])
here = os.path.join(results, "comparison/cell-repolish/p1/m5e9/ebpl-parametric")
other = next(c for c in grid["cells"] if c["index"] != cell["index"])
expected = {"truth": f'{cell["index"]}: {cell["delta_log_likelihood"] - 3:.1f} → {cell["delta_log_likelihood"]:.1f}',
            "below": sum(c["delta_log_likelihood"] < -1 for c in grid["cells"])}
other["delta_log_likelihood"] += 0.25  # the re-collect made before the switch: one cell 0.25 off
save(grid, os.path.join(here, "grid.json"))
other["delta_log_likelihood"] -= 0.25
cell["delta_log_likelihood"] -= 3  # one start: the truth's cell 3 nats lower
expected["below_before"] = sum(c["delta_log_likelihood"] < -1 for c in grid["cells"])
save(grid, os.path.join(here, "one-start/grid.json"))
json.dump(expected, open(os.path.join(results, "comparison/expected.json"), "w"))
PY
# make report-partial (a reproduction made in parts) writes the claims, timings and report of
# what is finished; here everything is, so no run is 'not run' and the claims are those of make.
dag report-partial >"$work/partial.log" 2>&1 || { tail -5 "$work/partial.log"; fail "make report-partial failed"; }
"$PYTHON" - "$results/report-partial.md" "$results/comparison/expected.json" <<'PY' || fail "the report's comparison sections do not show the stand-ins"
import json, re, sys
text, expected = open(sys.argv[1]).read(), json.load(open(sys.argv[2]))
section = lambda title: text[text.index(title):].split("\n### ")[0]
mge = section("### 4.4 ")
row = re.search(r"^\| p1/m5e9/decomposed-parametric \| stellar MGE \| (.*) \|$", mge, re.M)
assert row, "no stellar-MGE row in 4.4"
cells = [c.strip() for c in row.group(1).split("|")]
assert cells[0] == "1.07" and cells[1] == "123.4" and cells[2] == "(1, 2)", cells
assert re.search(r"^\| p1/m5e9/decomposed-parametric \| 3 cored Sérsics \(the DAG's\) \|", mge, re.M), "no DAG row in 4.4"
repolish = section("### 4.5 ")
row = re.search(r"^\| p1/m5e9/ebpl-parametric \| (.*) \|$", repolish, re.M)
assert row, "no re-collected row in 4.5"
cells = [c.strip() for c in row.group(1).split("|")]
assert cells[3] == expected["truth"], (cells[3], expected["truth"])
assert cells[4] == "1/9", cells[4]  # only the truth's cell rose
assert cells[5] == f'{expected["below_before"]} → {expected["below"]}', cells[5]
assert cells[6] == "0.250", cells[6]
PY
rm -rf "$results/comparison"
grep -q "^\*\*Partial report\*\*" "$results/report-partial.md" || fail "report-partial.md does not say it is partial"
grep -q "| not run | | |" "$results/report-partial.md" && fail "report-partial.md has a run not run after a complete DAG"
cmp -s "$results/claims.json" "$results/claims-partial.json" || "$bin/compare" "$results/claims-partial.json" \
  "$results/claims.json" --tolerances "$ref/tolerances.json" -q || fail "the partial claims differ from make's"
# make report-again remakes the claims, timings and report from the results alone, as make made them.
cp "$results/report.md" "$work/report-make.md"
touch "$work/before-again"
dag report-again >"$work/again.log" 2>&1 || { tail -5 "$work/again.log"; fail "make report-again failed"; }
[[ -z "$(find "$results" -name '*.time' -newer "$work/before-again" | head -1)" ]] ||
  fail "report-again ran a DAG step: $(find "$results" -name '*.time' -newer "$work/before-again" | head -3)"
# (Its timings count the steps this test ran since, e.g. the extra residual figure above.)
before_timings() { sed '/^## 6. Timings/q' "$1"; }
cmp -s <(before_timings "$results/report.md") <(before_timings "$work/report-make.md") ||
  { diff <(before_timings "$work/report-make.md") <(before_timings "$results/report.md") | head -10
    fail "report-again's report differs from make's"; }
# A refine rerun on a re-collected grid reuses its finished search in a fraction of a second;
# the timings count the search's wall time (refine.json's wall_s), not the re-read's.
"$PYTHON" - "$root/tools/report" "$results/p1/m5e9/ebpl-parametric/refine.json" <<'PY' \
  || fail "timings.py does not count a reused refine search at its own cost"
import json, sys
sys.path.insert(0, sys.argv[1])
import timings
search = json.load(open(sys.argv[2]))["wall_s"]
assert timings.refine_cost(sys.argv[2], search / 1000, search / 2000) == (search, None)
assert timings.refine_cost(sys.argv[2], search, 0.9 * search) == (search, 0.9 * search)
PY
# The report's settings table shows a profile variable continued over lines (full.mk's
# GRID_OPTIONS) whole, as make joins it, not cut at the backslash.
"$PYTHON" - "$root/tools/report" "$work/continued.mk" <<'PY' || fail "make_report.py cuts a continued profile variable"
import sys
sys.path.insert(0, sys.argv[1])
import make_report
open(sys.argv[2], "w").write("A := --x 1 \\\n     --y 2 \\\n  --z 3\nB ?= b\n")
assert make_report.profile_settings(sys.argv[2]) == [("A", "--x 1 --y 2 --z 3"), ("B", "b")], \
    make_report.profile_settings(sys.argv[2])
PY
# A refine made from another version of its grid is flagged, not shown as the grid's
# (make_report.refine_columns; the claims do the same in lib/compare/claims.cpp).
"$PYTHON" - "$root/tools/report" "$results/p1/m5e9/ebpl-parametric" "$work/regrid.json" <<'PY' || fail "make_report.py shows a refine of an earlier grid as the grid's"
import json, sys
sys.path.insert(0, sys.argv[1])
import make_report
folder, copy = sys.argv[2], sys.argv[3]
refine = json.load(open(folder + "/refine.json"))
assert not refine.get("skipped"), "the tiny m5e9 eBPL grid is refined"
# The grid's dL given as the refine's own (the tiny refines end far below their cells, which
# the report calls not converged: checked below).
own = refine["delta_log_likelihood"]
mass, inside = make_report.refine_columns(refine, folder + "/refine.json", own, folder + "/grid.json")
assert mass[0].isdigit() and mass.endswith(f", Δ lnL {refine['delta_log_likelihood']:.1f}"), mass
truth = refine["truth"]
expected = (f"{'yes' if truth['log10_m200_inside_99'] else 'no'} (true {truth['log10_m200']:.2f}, "
            f"{truth['mass_bias_factor']:.3g}×, {truth['distance']:.2f}\" away)")
assert inside == expected, (inside, expected)
assert abs(10 ** (refine["posterior"]["subhalo.log10_m200"]["median"] - truth["log10_m200"])
           - truth["mass_bias_factor"]) < 1e-6 * truth["mass_bias_factor"], "mass_bias_factor is the median's"
grid = json.load(open(folder + "/grid.json"))
grid["cells"][0]["delta_log_likelihood"] += 1.0
json.dump(grid, open(copy, "w"))
mass, _ = make_report.refine_columns(refine, folder + "/refine.json", 1e3, copy)
assert mass.startswith("refine of an earlier grid"), mass
mass, inside = make_report.refine_columns(refine, folder + "/refine.json", own + 10.5, folder + "/grid.json")
assert mass.startswith("not converged: ") and inside == "–", (mass, inside)
PY
if [[ -n "$(find "$results" -name '.tmp.*')" ]]; then
  fail "temporary files left behind: $(find "$results" -name '.tmp.*' | head -3)"
fi

# Nothing to do the second time (make -q cannot tell: the git-commit header is always
# checked, so the tools always look possibly stale to it).
dag experiments >"$work/make2.log" 2>&1 || { tail -20 "$work/make2.log"; fail "the second make failed"; }
if grep -q 'scripts/timed.sh' "$work/make2.log"; then
  fail "a second make reran steps: $(grep -m3 -o 'scripts/timed.sh [^ ]*' "$work/make2.log" | tr '\n' ' ')"
fi

# make status counts the finished run: every step done, none left, none running.
steps_done=$(find "$results" -name '*.time' | wc -l)
status_line="$(dag -s status 2>&1)"
[[ "$status_line" =~ ": $steps_done tool steps done ("[0-9]+\.[0-9]" CPU h), 0 to run (0 running now)"$ ]] \
  || fail "make status of the finished run: '$status_line' (expected $steps_done done, 0 to run)"
# A step killed at a sitting's end leaves its .tmp record behind: not running. A step started
# a minute ago (its .tmp fresh), or one whose 30-second CPU sample is fresh, is.
fit_folder="$results/p1/m5e9/ebpl-parametric"
touch -d '10 minutes ago' "$fit_folder/.refine.json.time.tmp" "$fit_folder/cells/.3.json.time.tmp" "$fit_folder/.grid.json.time.tmp"
touch -d '1 minute ago' "$fit_folder/cells/.3.json.time.partial"
touch "$fit_folder/.baseline.json.time.tmp"
status_line="$(dag -s status 2>&1)"
rm -f "$fit_folder"/.*.time.tmp "$fit_folder"/cells/.3.json.time.*
[[ "$status_line" == *"(2 running now)" ]] || fail "make status counts a killed step as running: '$status_line' (expected 2 running)"

# A changed settings file reruns its downstream steps and nothing upstream: touching the
# eBPL parametric pipeline makes its smooth fit, grid and refine stale, not the galaxy or the
# decomposed fits.
plan="$(dag -n experiments -W tests/reference/dag/pipelines/parametric-ebpl.json 2>&1)"
grep -q 'timed.sh [^ ]* bin/fit-smooth .*ebpl-parametric' <<<"$plan" || fail "a changed pipeline file does not rerun its fit"
grep -q 'timed.sh [^ ]* bin/grid-search .*ebpl-parametric.*--cell 8' <<<"$plan" || fail "a changed pipeline file does not rerun its grid cells"
if grep -q 'timed.sh [^ ]* bin/\(galaxy\|kappa-map\|mge-fit\|simulate\)\|timed.sh [^ ]* bin/fit-smooth .*decomposed' <<<"$plan"; then
  fail "a changed eBPL pipeline reruns unrelated steps"
fi

# A decomposed pixelised fit brings the decomposed parametric fit of its dataset (even when
# RUN_FITS does not name it) and takes its mass priors from that fit's smooth.json.
# Planned (make -n) in an empty results folder: the stamps make writes while reading the
# Makefile must not touch this DAG's.
planned="$work/planned"
plan="$(dag -n RESULTS="$planned" PIPELINES=experiments/pipelines RUN_FITS=decomposed-pixelised \
  "$planned/p1/smooth/decomposed-pixelised/smooth.json" 2>&1)" ||
  fail "no plan for a decomposed pixelised fit: $(tail -3 <<<"$plan")"
grep -q "timed.sh [^ ]* bin/fit-smooth .*--model decomposed --source pixelised .*--external-priors $planned/p1/smooth/decomposed-parametric/smooth.json" <<<"$plan" ||
  fail "the decomposed pixelised fit does not take its priors from the decomposed parametric fit"
grep -q "timed.sh [^ ]* bin/fit-smooth .*--model decomposed --source parametric" <<<"$plan" ||
  fail "the decomposed pixelised fit does not bring the decomposed parametric fit"

# GRID_PIXELISED_OPTIONS (the full profile's surrogate) reach the grids of pixelised fits only,
# GRID_PIXELISED_COLLECT_OPTIONS (its second start per cell) their collects only.
plan="$(dag -n RESULTS="$planned" PIPELINES=experiments/pipelines RUN_FITS='ebpl-pixelised ebpl-parametric' \
  GRID_PIXELISED_OPTIONS='--surrogate-polish-calls 7' GRID_PIXELISED_COLLECT_OPTIONS='--repolish-cells-from-baseline 11' \
  "$planned/p1/smooth/ebpl-pixelised/grid.json" "$planned/p1/smooth/ebpl-parametric/grid.json" 2>&1)" ||
  fail "no plan for the pixelised and parametric grids: $(tail -3 <<<"$plan")"
[[ $(grep -c "timed.sh [^ ]*ebpl-pixelised[^ ]* bin/grid-search .*--surrogate-polish-calls 7" <<<"$plan") == 11 ]] ||
  fail "GRID_PIXELISED_OPTIONS missing from a pixelised grid's baseline, cells or collect"
grep -q "timed.sh [^ ]*ebpl-parametric[^ ]* bin/grid-search .*--surrogate" <<<"$plan" &&
  fail "GRID_PIXELISED_OPTIONS given to a parametric grid"
[[ $(grep -c "timed.sh [^ ]* bin/grid-search .*--repolish-cells-from-baseline 11" <<<"$plan") == 1 ]] &&
  grep -q "timed.sh [^ ]*ebpl-pixelised/grid.json bin/grid-search .*--collect .*--repolish-cells-from-baseline 11" <<<"$plan" ||
  fail "GRID_PIXELISED_COLLECT_OPTIONS not given to the pixelised collect alone"
grep -q "timed.sh [^ ]*ebpl-parametric/cells/4.json bin/grid-search" <<<"$plan" ||
  fail "the parametric grid is not planned: $(grep -m2 'grid-search' <<<"$plan")"

# LAUNCH (e.g. 'srun -n1 -c4') prefixes every tool step of the DAG: planned in an empty folder,
# each scripts/timed.sh call follows it; run for real, a logging launcher sees the galaxy step.
printf '#!/usr/bin/env bash\necho "$*" >> "$(dirname "$0")/launched.log"\nexec "$@"\n' > "$work/launch.sh"
chmod +x "$work/launch.sh"
plan="$(dag -n RESULTS="$work/launched" LAUNCH="$work/launch.sh" experiments 2>&1)" || fail "no plan with LAUNCH"
timed_calls=$(grep -o 'scripts/timed.sh' <<<"$plan" | wc -l)
launched_calls=$(grep -o "$work/launch.sh scripts/timed.sh" <<<"$plan" | wc -l)
((timed_calls > 50 && launched_calls == timed_calls)) ||
  fail "LAUNCH prefixes $launched_calls of the $timed_calls tool steps planned"
dag RESULTS="$work/launched" LAUNCH="$work/launch.sh" "$work/launched/galaxy/particles.fits" >"$work/launch.out" 2>&1 ||
  { tail -5 "$work/launch.out"; fail "the galaxy step through LAUNCH"; }
grep -q "^scripts/timed.sh $work/launched/galaxy/particles.fits bin/galaxy " "$work/launched.log" ||
  fail "the launcher did not run the galaxy step: $(cat "$work/launched.log" 2>/dev/null)"
[[ -f "$work/launched/galaxy/particles.fits.time" ]] || fail "the launched step recorded no time"

# The comparison is not blind: a seed change of one cell's sampler moves its result outside
# the tolerances, and so does a perturbed number in the reference.
cell="p1/m5e9/ebpl-parametric/cells/4.json"
mkdir -p "$work/reseeded/cells"
cp "$results/p1/m5e9/ebpl-parametric/baseline."* "$work/reseeded/"
"$bin/grid-search" "$results/p1/m5e9/dataset.fits" "$results/p1/m5e9/ebpl-parametric/smooth.json" --cell 4 \
  --cells-per-side 3 --half-extent 1.0 --live-points 10 --baseline-live-points 15 --dlogz 2 --sampler-method slice \
  --seed 2 --threads 1 -q -o "$work/reseeded"
set +e
"$bin/compare" "$work/reseeded/cells/4.json" "$results/$cell" --tolerances "$ref/tolerances.json" -q >/dev/null 2>&1
status=$?
set -e
((status == 5)) || fail "compare accepted a cell run with another seed (exit $status, expected 5)"
$PYTHON - "$ref/results/p1/m5e9/decomposed-parametric/grid.json" "$work/perturbed.json" <<'EOF'
import json, sys
grid = json.load(open(sys.argv[1]))
grid["max"]["delta_log_likelihood"] += 0.2
json.dump(grid, open(sys.argv[2], "w"))
EOF
set +e
"$bin/compare" "$work/perturbed.json" "$ref/results/p1/m5e9/decomposed-parametric/grid.json" \
  --tolerances "$ref/tolerances.json" -q >/dev/null 2>&1
status=$?
set -e
((status == 5)) || fail "compare accepted max Delta lnL moved by 0.2 (exit $status, expected 5)"
# tools/report/truth_gap.py on the DAG's fits: the truth's chi^2 on a fit's mask is a chi^2 of
# N pixels (within 5 sd), and no fit's maximum beats the truth by more than its parameters allow
# (gap >= -(k/2 + 5 sqrt(k/2))).
$PYTHON "$root/tools/report/truth_gap.py" "$results" -o "$work/truth_gap.md" || fail "truth_gap.py failed"
$PYTHON - "$work/truth_gap.json" "$results" <<'PY' || fail "truth_gap.py's figures are off"
import json, math, sys
rows = json.load(open(sys.argv[1]))["rows"]
assert len(rows) >= 4, f"expected the 4 parametric fits, got {len(rows)}"
for r in rows:
    n = r["pixels"]
    assert abs(r["chi_squared_truth"] - n) < 5 * math.sqrt(2 * n), r
    k = len(json.load(open(f"{sys.argv[2]}/{r['run']}/smooth.json"))["parameters"])
    assert r["gap"] >= -(k / 2 + 5 * math.sqrt(k / 2)), r
PY
# A run restored on another machine from its small outputs (scripts/copy-small-outputs.py with
# the refines' samples, then scripts/restore-run.sh) runs only what it had not finished: here the
# copy lacks one refine, which (with its figure and the claims) is all the restore plans; made, it is the refine of the first run.
# The datasets are made again and the smooth fits reuse their searches by content; their step
# times are the first run's.
copy="$work/copy"
"$PYTHON" "$root/scripts/copy-small-outputs.py" "$results" "$copy" --gzip 'refine_search.samples.fits' 2>/dev/null ||
  fail "copy-small-outputs of the DAG's results"
unfinished=p1/m5e9/ebpl-parametric
rm -f "$copy/$unfinished"/refine* "$copy/$unfinished"/fig7_corner.png*
restored="$work/restored"
(cd "$root" && env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS scripts/restore-run.sh "$copy" PROFILE=tiny RESULTS="$restored" \
  TOOL_DEPENDENCY=order-only experiments) >"$work/restore.log" 2>&1 || { tail -10 "$work/restore.log"; fail "restore-run.sh failed"; }
planned_steps=$(sed -n '/steps make would run/,$p' "$work/restore.log" | grep -o "$restored/[^ ]*" | sed "s#^$restored/##" | sort | tr '\n' ' ')
[[ "$planned_steps" == "claims.json $unfinished/fig7_corner.png $unfinished/refine.json " ]] ||
  fail "the restore plans '$planned_steps', expected the unfinished refine, its figure and the claims"
for file in p1/m5e9/dataset.fits.time p1/m5e9/ebpl-parametric/smooth.json.time p1/m5e9/ebpl-parametric/cells/4.json.time \
    p1/m5e9/decomposed-parametric/refine_search.samples.fits; do
  cmp -s "$restored/$file" "$results/$file" || fail "the restore did not keep the first run's $file"
done
[[ -n "$(find "$restored/p1/m5e9/ebpl-parametric" -maxdepth 1 -name '*.fit.fits' | head -1)" ]] ||
  fail "the restored smooth fit's images were not remade"
dag RESULTS="$restored" "$restored/$unfinished/refine.json" >"$work/restored-refine.log" 2>&1 ||
  { tail -5 "$work/restored-refine.log"; fail "the restored run's refine"; }
"$bin/compare" "$restored/$unfinished/refine.json" "$results/$unfinished/refine.json" --tolerances "$ref/tolerances.json" -q ||
  fail "the restored run's refine differs from the first run's"
# A copy whose MGE fit does not give the run's datasets (one Gaussian 1% heavier) is refused:
# its smooth fits are fitted afresh and come out different.
cp -a "$copy" "$work/copy-other"
"$PYTHON" - "$work/copy-other/p1/mge-stars.json" <<'PY'
import json, sys
document = json.load(open(sys.argv[1]))
document["mass"][0]["gaussians"][0]["kappa0"] *= 1.01
json.dump(document, open(sys.argv[1], "w"))
PY
if (cd "$root" && env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS scripts/restore-run.sh "$work/copy-other" PROFILE=tiny \
    RESULTS="$work/restored-other" TOOL_DEPENDENCY=order-only experiments) >"$work/restore-other.log" 2>&1; then
  fail "a copy that does not give the run's datasets was restored"
fi
grep -q "smooth.json: differs from the copy's" "$work/restore-other.log" ||
  fail "the refused restore's message: $(tail -2 "$work/restore-other.log")"
echo "dag_tiny: ok in $((SECONDS - start)) s"
