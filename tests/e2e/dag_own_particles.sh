#!/usr/bin/env bash
# Your own galaxy through the DAG (DESIGN.md §1.3; experiments/reproduce.mk PARTICLES): a
# particle table written by another program (astropy: an unrelated HDU first, the columns in
# another order and types, an extra column) replaces the built-in galaxy, with its own lines of
# sight and subhalo position. The tiny profile runs its maps, MGE and light fits and a dataset
# through the real tools; the galaxy is never drawn, the dataset's subhalo is the user's, the
# report names the particles, another PARTICLES file remakes the maps, and a file that is not a
# particle table stops make with the file and the table named, leaving no map. ~30 s.
set -euo pipefail
root="${SUBLENS_ROOT:?run through scripts/run-tests.sh}"
bin="${SUBLENS_BIN:-$root/bin}"
PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c "import astropy, numpy" 2>/dev/null || exit 77
work="$PWD"
fail() { echo "dag_own_particles: $*" >&2; exit 1; }
dag() {
  env -u MAKEFLAGS -u MAKELEVEL -u MFLAGS make --no-print-directory -C "$root" PROFILE=tiny TOOL_DEPENDENCY=order-only \
    PROJECTIONS_FILE="$work/projections.json" DATASETS_FILE="$work/datasets.json" "$@"
}

"$bin/galaxy" --model "$root/experiments/galaxy.json" --particles 100000 --seed 7 -q -o drawn.fits
"$PY" - <<'PYEOF'
import json
import numpy as np
from astropy.io import fits
t = fits.open("drawn.fits")["PARTICLES"].data
n = len(t)
columns = [fits.Column(name="TYPE", format="I", array=t["TYPE"].astype(np.int16)),
           fits.Column(name="MASS", format="D", array=t["MASS"]),
           fits.Column(name="VX", format="E", array=np.zeros(n, dtype=np.float32)),
           fits.Column(name="Z", format="E", array=t["Z"].astype(np.float32)),
           fits.Column(name="Y", format="E", array=t["Y"].astype(np.float32)),
           fits.Column(name="X", format="E", array=t["X"].astype(np.float32))]
fits.HDUList([fits.PrimaryHDU(), fits.ImageHDU(np.zeros((4, 4)), name="NOTES"),
              fits.BinTableHDU.from_columns(columns, name="PARTICLES")]).writeto("mine.fits")
fits.HDUList([fits.PrimaryHDU(np.zeros((4, 4)))]).writeto("not-particles.fits")
fits.HDUList([fits.PrimaryHDU(), fits.BinTableHDU.from_columns(columns)]).writeto("unnamed.fits")
json.dump({"schema": "sublens/projections", "version": 1, "projections": {
    "p1": {"theta_deg": 30.0, "phi_deg": 45.0, "roll_deg": 0.0, "description": "the user's line of sight"}}},
    open("projections.json", "w"))
json.dump({"schema": "sublens/datasets", "version": 1, "projections": {"p1": {"subhalo_centre": [0.5, -0.6]}},
           "datasets": {"smooth": {"subhalo_m200": None}, "m5e9": {"subhalo_m200": 5e9}}}, open("datasets.json", "w"))
PYEOF

results="$work/own"
dag RESULTS="$results" PARTICLES="$work/mine.fits" "$results/p1/m5e9/dataset.fits" "$results/p1/light.json" \
  >make.log 2>&1 || { tail -20 make.log; fail "the DAG on the user's particles failed"; }
[[ ! -e "$results/galaxy" ]] || fail "the built-in galaxy was drawn although PARTICLES was given"
grep -qF "bin/kappa-map $work/mine.fits " make.log || fail "kappa-map did not read the user's particles"
"$PY" - "$results" <<'PYEOF' || fail "the maps or the dataset are not the user's"
import hashlib, json, sys
from astropy.io import fits
results = sys.argv[1]
report = json.load(open(f"{results}/p1/report.json"))
total = report["particles"]
mine = fits.open("mine.fits")["PARTICLES"].data
assert (total["stars"], total["dark"]) == ((mine["TYPE"] == 4).sum(), (mine["TYPE"] == 0).sum()), total
provenance = json.load(open(f"{results}/p1/report.json"))["provenance"]
sha = hashlib.sha256(open("mine.fits", "rb").read()).hexdigest()
assert any(i.get("sha256") == sha for i in provenance["inputs"]), provenance["inputs"]
truth = json.load(open(f"{results}/p1/m5e9/truth.json"))
subhalo = [m for m in truth["model"]["mass"] if m["type"] == "nfw_m200"]
assert len(subhalo) == 1 and subhalo[0]["centre"] == [0.5, -0.6], subhalo
PYEOF
# (Plans are captured, then searched: grep -q would end make's pipe early under pipefail.)
plan=$(dag -n RESULTS="$results" PARTICLES="$work/mine.fits" "$results/p1/m5e9/dataset.fits" 2>&1) ||
  fail "make -n failed: $plan"
if grep -q 'scripts/timed.sh' <<<"$plan"; then fail "a second make would rerun steps"; fi
# The report names the particles, and the subhalo column reads the user's datasets file.
plan=$(dag -n RESULTS="$results" PARTICLES="$work/mine.fits" "$results/report.md" 2>&1) || fail "make -n report failed: $plan"
grep -qF -- "--datasets-file $work/datasets.json --particles $work/mine.fits " <<<"$plan" ||
  fail "the report is not told of the user's particles"
# Without PARTICLES, the folder of the user's run is refused, not taken for the built-in galaxy's.
if plan=$(dag -n RESULTS="$results" "$results/report.md" 2>&1); then fail "the built-in galaxy was planned over the user's run"; fi
grep -qF "$results holds a run on your own particles (PARTICLES=$work/mine.fits)" <<<"$plan" || fail "unclear refusal: $plan"

# Another particle file, even an older one, remakes the maps; so does the built-in galaxy's
# folder given PARTICLES (here the tiny reference run's layout: its maps made first).
cp mine.fits mine2.fits && touch -d @1000000000 mine2.fits
plan=$(dag -n RESULTS="$results" PARTICLES="$work/mine2.fits" "$results/p1/kappa.fits" 2>&1) || fail "make -n failed: $plan"
grep -qF "bin/kappa-map $work/mine2.fits " <<<"$plan" || fail "another PARTICLES file does not remake the maps"
builtin="$work/builtin"
dag RESULTS="$builtin" "$builtin/p1/kappa.fits" >builtin.log 2>&1 || { tail -5 builtin.log; fail "the built-in maps failed"; }
plan=$(dag -n RESULTS="$builtin" PARTICLES="$work/mine2.fits" "$builtin/p1/kappa.fits" 2>&1) || fail "make -n failed: $plan"
grep -qF "bin/kappa-map $work/mine2.fits " <<<"$plan" || fail "the built-in galaxy's maps are kept for PARTICLES"

# A PARTICLES file that does not exist is named before anything runs.
if plan=$(dag -n RESULTS="$work/none" PARTICLES=nowhere.fits "$work/none/p1/kappa.fits" 2>&1); then fail "a missing PARTICLES file was accepted"; fi
grep -qF "PARTICLES=nowhere.fits: no such file" <<<"$plan" || fail "unclear error for a missing PARTICLES file: $plan"

# Not a particle table: make stops with the file and the table named, and no map is left.
if dag RESULTS="$work/bad" PARTICLES="$work/not-particles.fits" "$work/bad/p1/kappa.fits" >bad.log 2>&1; then
  fail "make accepted a file without a PARTICLES table"
fi
grep -qF "not-particles.fits: no PARTICLES table; got only the primary HDU" bad.log || { cat bad.log; fail "the error names neither the file nor the table"; }
[[ -z $(find "$work/bad/p1" -name '*kappa*') ]] || fail "a map was left from the bad particle file"
# The table without its EXTNAME is said to be there, unnamed.
if "$bin/kappa-map" unnamed.fits --line-of-sight 0,0,1 --size 20 --pixel-scale 0.2 -q -o u.fits 2>unnamed.err; then
  fail "kappa-map accepted a table without the name PARTICLES"
fi
grep -qF "unnamed.fits: no PARTICLES table; got extensions (unnamed); expected a binary table PARTICLES" unnamed.err ||
  fail "unclear error for an unnamed table: $(cat unnamed.err)"
echo "dag_own_particles: ok"
