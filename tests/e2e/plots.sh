#!/usr/bin/env bash
# The result-figure scripts (tools/plot/fig5, fig6, fig7) on small synthetic inputs written here in the
# suite's formats (a dataset FITS with CENTRAL, a fit's .fit.fits and result JSON, a 3x3 grid.json, two
# weighted samples tables, a truth.json): each writes a non-empty PNG; bad inputs give a one-line error
# naming the file and key, and no PNG.
set -euo pipefail
PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c 'import matplotlib, numpy, astropy' 2>/dev/null || { echo "no matplotlib/numpy/astropy"; exit 77; }
root="${SUBLENS_ROOT:-$(cd "$(dirname "$0")/../.." && pwd)}"
plot="$root/tools/plot"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$PY" - <<'PYEOF'
import json
import numpy as np
from astropy.io import fits

n, scale = 40, 0.05
off = (np.arange(n) - (n - 1) / 2) * scale
x, y = np.meshgrid(off, off)
r = np.hypot(x, y)
ring = np.exp(-0.5 * ((r - 0.7) / 0.08) ** 2)
rng = np.random.default_rng(3)
noise = np.full((n, n), 0.05)
data = ring + noise * rng.standard_normal((n, n))
model = ring * 0.98
mask = (r < 0.95 * n * scale / 2).astype(float)
central = (r < 0.2).astype(float)

def image(name, values):
    h = fits.ImageHDU(values, name=name)
    for a in (1, 2):
        h.header[f"CRPIX{a}"] = 0.5 * (n + 1); h.header[f"CRVAL{a}"] = 0.0; h.header[f"CDELT{a}"] = scale
    h.header["PIXSCALE"] = scale
    return h

psf = np.outer(*(2 * [np.exp(-0.5 * (np.arange(5) - 2) ** 2)])); psf /= psf.sum()
fits.HDUList([fits.PrimaryHDU(), image("DATA", data), image("NOISE", noise), fits.ImageHDU(psf, name="PSF"),
              image("MASK", mask), image("NOISELESS", ring), image("CENTRAL", central)]).writeto("data.fits")
fits.HDUList([fits.PrimaryHDU(), image("MODEL", model), image("RESIDUAL", data - model),
              image("NORMALISED_RESIDUAL", (data - model) / noise), image("MASK", mask)]).writeto("main.fit.fits")
json.dump({"schema": "sublens/result", "version": 1, "provenance": {}, "posterior": {},
           "fit": {"chi_squared_per_pixel": 1.03}}, open("main.json", "w"))

side, half = 3, 1.0
size = 2 * half / side
cells = []
for k in range(side * side):
    column, row = k % side, k // side
    cx, cy = -half + (column + 0.5) * size, -half + (row + 0.5) * size
    dl = 14.0 * np.exp(-((cx - 0.7) ** 2 + (cy - 0.1) ** 2) / 0.3) - 0.5
    cells.append({"index": k, "column": column, "row": row,
                  "bounds": [cx - size / 2, cx + size / 2, cy - size / 2, cy + size / 2],
                  "delta_log_likelihood": dl, "delta_log_evidence": dl - 3.0,
                  "best": {"x": cx + 0.1, "y": cy - 0.05, "log10_m200": 9.0}})
best = int(np.argmax([c["delta_log_likelihood"] for c in cells]))
json.dump({"schema": "sublens/grid", "version": 1, "provenance": {},
           "grid": {"cells_per_side": side, "half_extent": half}, "cells": cells,
           "max": {"delta_log_likelihood": cells[best]["delta_log_likelihood"], "cell": best,
                   "column": cells[best]["column"], "row": cells[best]["row"], "verdict": "detection",
                   "best": cells[best]["best"]}}, open("grid.json", "w"))

truth = {"schema": "sublens/simulation-truth", "version": 1,
         "model": {"mass": [{"type": "sie", "centre": [0, 0]},
                            {"type": "nfw_m200", "name": "subhalo", "centre": [0.81, 0.12], "m200": 5e9}]}}
json.dump(truth, open("truth.json", "w"))

def samples(name, centre, log_m, spread):
    count = 4000
    points = rng.normal(0, 2.0, (count, 3)) * np.array([spread, spread, 3 * spread]) + np.array([*centre, log_m])
    offsets = (points - np.array([*centre, log_m])) / np.array([spread, spread, 3 * spread])
    weight = np.exp(-0.5 * (offsets ** 2).sum(axis=1) * (1 - 1 / 4.0))  # posterior / proposal
    cols = [fits.Column(name="WEIGHT", format="D", array=weight / weight.sum()),
            fits.Column(name="LOG_L", format="D", array=np.log(weight)),
            fits.Column(name="lens.einstein_radius", format="D", array=np.full(count, 0.85)),
            fits.Column(name="subhalo.centre_x", format="D", array=points[:, 0]),
            fits.Column(name="subhalo.centre_y", format="D", array=points[:, 1]),
            fits.Column(name="subhalo.m200", format="D", array=10 ** points[:, 2])]
    fits.HDUList([fits.PrimaryHDU(), fits.BinTableHDU.from_columns(cols, name="SAMPLES")]).writeto(name)

samples("a.samples.fits", (0.8, 0.1), 9.6, 0.05)
samples("b.samples.fits", (0.85, 0.15), 9.9, 0.1)
PYEOF

check_png() { [[ -s "$1" ]] || fail "$1 not written"; "$PY" -c "import sys; sys.exit(open('$1','rb').read(8) != b'\x89PNG\r\n\x1a\n')" || fail "$1 is not a PNG"; }

"$PY" "$plot/fig5_fit_residuals.py" --data data.fits --fit smooth=main.fit.fits --result smooth=main.json \
  --half-width 1 -o fig5.png || fail "fig5"
check_png fig5.png
# --smooth takes the fit and the chi^2 of the search a smooth.json names, beside it.
mkdir -p chain && cp main.fit.fits chain/last.fit.fits && cp main.json chain/last.json
echo '{"schema": "sublens/result", "version": 1, "search": "last"}' > chain/smooth.json
"$PY" "$plot/fig5_fit_residuals.py" --data data.fits --smooth "p1 smooth=chain/smooth.json" -o fig5-smooth.png \
  || fail "fig5 from a smooth.json"
check_png fig5-smooth.png
"$PY" "$plot/fig6_delta_l_map.py" --grid grid.json --truth truth.json -o fig6.png || fail "fig6"
check_png fig6.png
"$PY" "$plot/fig6_delta_l_map.py" --grid p1=grid.json --grid p1-again=grid.json --quantity logz -o fig6z.png \
  || fail "fig6 two panels, logz"
check_png fig6z.png
# Each figure records its provenance in its PNG text chunks (tools/plot/provenance.py): the
# script, the commit, the command line and the sha256 of every input named on it.
"$PY" - fig6z.png <<'PYEOF' || fail "fig6z.png lacks its provenance"
import hashlib, sys
from PIL import Image
info = Image.open(sys.argv[1]).info
assert info.get("Software") == "sublens fig6_delta_l_map.py", info
assert "--grid p1=grid.json --grid p1-again=grid.json --quantity logz -o fig6z.png" in info.get("Description", ""), info
assert info.get("Source"), info
digest = hashlib.sha256(open("grid.json", "rb").read()).hexdigest()
assert info.get("Comment") == f"grid.json sha256 {digest}", info  # one file, named twice
PYEOF
"$PY" "$plot/fig7_subhalo_corner.py" --samples 5e9=a.samples.fits --samples other=b.samples.fits \
  --truth truth.json -o fig7.png || fail "fig7"
check_png fig7.png

# The paper's layouts: six grids in rows of three with a colour scale per row and a truth per panel
# (Figs 6, 11, A1, A3); refines overlaid from their refine.json, a skipped one listed as not refined,
# a truth per run (Figs 7, 8, 12, 13, A2, A4); every refine skipped still gives a figure.
"$PY" - <<'PYEOF'
import json, os
os.makedirs("r1", exist_ok=True); os.makedirs("r2", exist_ok=True)
os.replace("a.samples.fits", "r1/refine_search.samples.fits")
os.symlink(os.path.abspath("r1/refine_search.samples.fits"), "a.samples.fits")
json.dump({"schema": "sublens/refine", "version": 1, "search": {"file": "refine_search.json"}}, open("r1/refine.json", "w"))
json.dump({"schema": "sublens/refine", "version": 1, "skipped": True, "reason": "max Delta L 1.7 is not above 5"},
          open("r2/refine.json", "w"))
t = json.load(open("truth.json")); t["model"]["mass"].pop(); json.dump(t, open("smooth-truth.json", "w"))
t = json.load(open("truth.json")); t["model"]["mass"][1]["m200"] = 5e8; json.dump(t, open("truth-5e8.json", "w"))
PYEOF
six=()
for p in p1 p2; do for d in smooth m5e8 m5e9; do
  t=truth.json; [[ $d == smooth ]] && t=smooth-truth.json
  six+=(--grid "$p $d=grid.json" --truth "$t")
done; done
"$PY" "$plot/fig6_delta_l_map.py" "${six[@]}" --columns 3 --colour-scale row --title "Fig. 6" -o fig6-six.png \
  || fail "fig6 in the paper's layout"
check_png fig6-six.png
"$PY" -c "import matplotlib.image as m, sys; h, w = m.imread('fig6-six.png').shape[:2]; sys.exit(not (w > h > w / 2))" \
  || fail "fig6-six.png is not two rows of three panels"
"$PY" "$plot/fig7_subhalo_corner.py" --samples other=b.samples.fits --refine 5e9=r1/refine.json --refine 5e8=r2/refine.json \
  --truth truth.json --truth truth.json --truth truth-5e8.json --title "Fig. 7" -o fig7-refines.png || fail "fig7 from refines"
check_png fig7-refines.png
"$PY" "$plot/fig7_subhalo_corner.py" --refine 5e8=r2/refine.json --title "Fig. 8" -o fig7-none.png || fail "fig7, all skipped"
check_png fig7-none.png

# What the figures plot: the scripts' readers give back the inputs' numbers (the PNG checks
# above see only that a figure was drawn).
"$PY" - "$plot" <<'PYEOF' || fail "the figures' data readers"
import sys, json
import numpy as np
sys.path.insert(0, sys.argv[1])
import fig5_fit_residuals as fig5, fig6_delta_l_map as fig6, fig7_subhalo_corner as fig7
assert fig5.chi2_of("main.json") == 1.03
cells = json.load(open("grid.json"))["cells"]
for quantity, key in (("logl", "delta_log_likelihood"), ("logz", "delta_log_evidence")):
    values, half, best, max_cell = fig6.read_grid("grid.json", quantity)
    assert half == 1.0 and values.shape == (3, 3) and len(best) == 9
    for c in cells:
        assert values[c["row"], c["column"]] == c[key], (quantity, c)
# The brightest plotted pixel is the cell nearest the made-up signal at (0.7, 0.1): column 2,
# row 1 of the 3 x 3 grid over +-1".
row, column = np.unravel_index(np.nanargmax(values), values.shape)
assert (column, row) == (2, 1), (column, row)
assert fig6.truth_position("truth.json") == (0.81, 0.12)
assert fig6.truth_position("smooth-truth.json") is None
points, weight = fig7.read_samples("r1/refine_search.samples.fits")
mean = (points * weight[:, None]).sum(axis=0)
assert abs(mean[0] - 0.8) < 0.01 and abs(mean[1] - 0.1) < 0.01 and abs(mean[2] - 9.6) < 0.03, mean
assert abs(weight.sum() - 1) < 1e-12
# Highest-density levels: the 40% set is the top cell alone, the 70% set the top two.
levels = fig7.credible_levels(np.array([[4.0, 3.0], [2.0, 1.0]]), [0.4, 0.7])
assert levels == [4.0, 3.0], levels
PYEOF

# Bad inputs: one line naming file and key, non-zero exit, no PNG.
expect_error() {
  local want="$1" png="$2"; shift 2
  if "$@" 2> err.txt; then fail "expected an error from: $*"; fi
  grep -qF -- "$want" err.txt || { cat err.txt; fail "error lacks '$want'"; }
  [[ $(wc -l < err.txt) -eq 1 ]] || { cat err.txt; fail "error is not one line"; }
  [[ ! -e "$png" ]] || fail "$png written despite the error"
}
"$PY" - <<'PYEOF'
import json
g = json.load(open("grid.json")); g["schema"] = "sublens/result"; json.dump(g, open("bad-grid.json", "w"))
g = json.load(open("grid.json")); del g["cells"][4]["column"]; json.dump(g, open("bad-cell.json", "w"))
t = json.load(open("truth.json")); t["model"]["mass"][1]["centre"] = [0.8]; json.dump(t, open("bad-truth.json", "w"))
from astropy.io import fits
with fits.open("main.fit.fits") as f:
    fits.HDUList([h.copy() for h in f if h.name != "NORMALISED_RESIDUAL"]).writeto("nores.fit.fits")
PYEOF
expect_error "bad-grid.json[schema]" x1.png "$PY" "$plot/fig6_delta_l_map.py" --grid bad-grid.json -o x1.png
expect_error "bad-cell.json[cells[4].column]: missing key" x2.png "$PY" "$plot/fig6_delta_l_map.py" --grid bad-cell.json -o x2.png
expect_error "bad-truth.json[model.mass[1].centre]" x3.png \
  "$PY" "$plot/fig7_subhalo_corner.py" --samples a.samples.fits --truth bad-truth.json -o x3.png
expect_error "main.json: cannot read FITS" x4.png "$PY" "$plot/fig7_subhalo_corner.py" --samples main.json -o x4.png
expect_error "nores.fit.fits[NORMALISED_RESIDUAL]" x5.png \
  "$PY" "$plot/fig5_fit_residuals.py" --data data.fits --fit nores.fit.fits -o x5.png
expect_error "--truth: given 2 times; expected once or once per grid (3)" x6.png "$PY" "$plot/fig6_delta_l_map.py" \
  --grid a=grid.json --grid b=grid.json --grid c=grid.json --truth truth.json --truth truth.json -o x6.png
expect_error "grid.json[search]: expected the name of the chain's last search" x8.png \
  "$PY" "$plot/fig5_fit_residuals.py" --data data.fits --smooth a=grid.json -o x8.png
expect_error "grid.json[schema]: not a refine result" x7.png "$PY" "$plot/fig7_subhalo_corner.py" --refine a=grid.json -o x7.png
# The Voronoi/Delaunay scan figure (bench/pixelised_scan.cpp's JSON): with the median roughness in the
# legend, and from an older JSON without it; a scan whose ln Z and radii differ in length is refused.
"$PY" - <<'PYEOF'
import json
x = [0.84 + 2e-4 * k for k in range(11)]
scan = lambda shift: {"log_evidence": [-(v - 0.85) ** 2 * 1e6 + shift for v in x], "roughness": 2.0, "median_roughness": 1.5}
doc = {"dataset": {"true_einstein_radius": 0.85},
       "scans": {"fine": {"einstein_radius": x, "step": 2e-4, "nearest_cell": scan(-10), "delaunay": scan(0)}}}
json.dump(doc, open("scan.json", "w"))
for m in ("nearest_cell", "delaunay"):
    del doc["scans"]["fine"][m]["median_roughness"]
json.dump(doc, open("scan-old.json", "w"))
doc["scans"]["fine"]["delaunay"]["log_evidence"].pop()
json.dump(doc, open("scan-bad.json", "w"))
PYEOF
"$PY" "$plot/voronoi_vs_delaunay.py" --scan scan.json -o scan.png || fail "voronoi_vs_delaunay"
check_png scan.png
"$PY" "$plot/voronoi_vs_delaunay.py" --scan scan-old.json -o scan-old.png || fail "voronoi_vs_delaunay without medians"
check_png scan-old.png
expect_error "scan-bad.json[scans.fine.delaunay.log_evidence]: 10 values for 11 radii" xs.png \
  "$PY" "$plot/voronoi_vs_delaunay.py" --scan scan-bad.json -o xs.png
echo "plots: fig5 (2 variants), fig6 (3 variants), fig7 (3 variants), the scan figure (2) and 9 error cases OK"

# The credible levels against the analytic 2-d Gaussian: the super-level set at level(p) holds mass p, and
# its radius is sqrt(-2 ln(1 - p)) sigma.
PLOT_DIR="$plot" "$PY" - <<'PYEOF' || fail "credible levels"
import importlib.util, os, sys
import numpy as np
sys.path.insert(0, os.environ["PLOT_DIR"])  # its helper module, as when run as a script
spec = importlib.util.spec_from_file_location("corner", os.path.join(os.environ["PLOT_DIR"], "fig7_subhalo_corner.py"))
corner = importlib.util.module_from_spec(spec); spec.loader.exec_module(corner)
edges = np.linspace(-6, 6, 401); c = 0.5 * (edges[1:] + edges[:-1]); x, y = np.meshgrid(c, c)
density = np.exp(-0.5 * (x**2 + y**2))
for p, level in zip(corner.CREDIBLE, corner.credible_levels(density, corner.CREDIBLE)):
    held = density[density >= level].sum() / density.sum()
    radius = np.sqrt(-2 * np.log(level))  # density is exp(-r^2/2) at the contour
    assert abs(held - p) < 2e-3, (p, held)
    assert abs(radius - np.sqrt(-2 * np.log(1 - p))) < 0.03, (p, radius)
PYEOF
echo "credible levels match the analytic Gaussian"
