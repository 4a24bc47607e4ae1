#!/usr/bin/env bash
# galaxy -> kappa-map on a small particle set: files, extensions, determinism, the particle
# map against the exact projection (--analytic) and the --report targets.
set -euo pipefail
B="$SUBLENS_BIN"; R="$SUBLENS_ROOT"; PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c "import astropy, numpy" 2>/dev/null || exit 77

"$B/galaxy" --model "$R/experiments/galaxy.json" --particles 60000 --seed 5 -o p.fits -q
"$B/galaxy" --model "$R/experiments/galaxy.json" --particles 60000 --seed 5 -o p_again.fits -q --threads 2
"$B/kappa-map" p.fits --projections "$R/experiments/projections.json" --projection p1 \
  --size 80 --pixel-scale 0.1 --outer-pixel-scale 2 --outer-size 50 -o k.fits --report-file r.json -q
"$B/kappa-map" --analytic --model "$R/experiments/galaxy.json" --projections "$R/experiments/projections.json" \
  --projection p1 --size 80 --pixel-scale 0.1 -o a.fits --report-file ra.json -q
# Smoothing lengths written by galaxy (H column) give the same map as computed by kappa-map;
# GLAMER's 2-D kernel as an option.
"$B/galaxy" --model "$R/experiments/galaxy.json" --particles 60000 --seed 5 --smoothing -o ph.fits -q
"$B/kappa-map" ph.fits --projections "$R/experiments/projections.json" --projection p1 \
  --size 80 --pixel-scale 0.1 -o kh.fits -q
"$B/kappa-map" p.fits --projections "$R/experiments/projections.json" --projection p1 \
  --size 80 --pixel-scale 0.1 --kernel glamer2d -o kg.fits -q
# Piping: the particle table through stdin.
"$B/kappa-map" - --line-of-sight 0,0,1 --size 20 --pixel-scale 0.2 -o k_stdin.fits -q < p.fits
"$B/kappa-map" p.fits --line-of-sight 0,0,1 --size 20 --pixel-scale 0.2 -o k_path.fits -q
"$PY" - <<'PYEOF'
import numpy as np
from astropy.io import fits
a, b = fits.open("k_stdin.fits"), fits.open("k_path.fits")
for e in ("KAPPA_STARS", "KAPPA_DARK", "KAPPA_TOTAL"):
    assert np.array_equal(a[e].data, b[e].data), "the map from stdin differs from the one by path: " + e
    assert a[e].data.sum() > 0, "empty map from stdin: " + e
PYEOF

"$PY" - <<'PYEOF'
import json, numpy as np
from astropy.io import fits
p = fits.open("p.fits"); q = fits.open("p_again.fits")
t = p["PARTICLES"].data
for c in ("X", "Y", "Z", "MASS", "TYPE"):
    assert c in t.columns.names, c
    assert np.array_equal(t[c], q["PARTICLES"].data[c]), "not deterministic across threads: " + c
assert set(np.unique(t["TYPE"])) == {0, 4}
k = fits.open("k.fits"); a = fits.open("a.fits")
for e in ("KAPPA_STARS", "KAPPA_DARK", "KAPPA_TOTAL", "KAPPA_STARS_WIDE", "KAPPA_DARK_WIDE", "KAPPA_TOTAL_WIDE"):
    assert e in k, e
h = k["KAPPA_TOTAL"].header
assert h["ZLENS"] == 0.2 and h["ZSOURCE"] == 2.5 and h["CDELT1"] == 0.1, h
assert np.allclose(k["KAPPA_TOTAL"].data, k["KAPPA_STARS"].data + k["KAPPA_DARK"].data)
# Particle map vs exact projection inside 2 arcsec: 60k particles give ~10% pixel noise.
n = 80; x = (np.arange(n) - (n - 1) / 2) * 0.1
r = np.hypot(*np.meshgrid(x, x))
sel = (r > 0.3) & (r < 2.0)
ratio = k["KAPPA_TOTAL"].data[sel] / a["KAPPA_TOTAL"].data[sel]
assert abs(np.median(ratio) - 1) < 0.05 and np.std(ratio) < 0.2, (np.median(ratio), np.std(ratio))
assert "H" in fits.open("ph.fits")["PARTICLES"].columns.names
assert np.allclose(fits.open("kh.fits")["KAPPA_TOTAL"].data, k["KAPPA_TOTAL"].data, rtol=1e-12, atol=0)
kg = fits.open("kg.fits")["KAPPA_TOTAL"].data
assert kg.shape == (80, 80) and fits.open("kg.fits")["KAPPA_TOTAL"].header["KERNEL"] == "glamer2d"
assert 0 < np.max(np.abs(kg / k["KAPPA_TOTAL"].data - 1)) < 0.5
rep = json.load(open("r.json")); rea = json.load(open("ra.json"))
assert rep["schema"] == "sublens.galaxy-report" and "provenance" in rep
te = rep["projections"]["p1"]["einstein_radius_arcsec"]; tea = rea["projections"]["p1"]["einstein_radius_arcsec"]
assert 0.8 < tea < 0.9 and abs(te - tea) < 0.1, (te, tea)
assert abs(rea["host"]["log10_m200"] - 13.14) < 0.005, rea["host"]
print("ok", te, tea)
PYEOF
