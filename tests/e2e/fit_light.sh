#!/usr/bin/env bash
# fit-light end to end: a map of two known cored Sersics (written here with numpy/astropy,
# paper eq. 1 with R^2 = q x'^2 + y'^2/q) -> the model JSON the decomposed model reads,
# parameters recovered, the residual FITS; bad maps -> clear errors and no output.
set -euo pipefail
PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c 'import numpy, astropy' 2>/dev/null || { echo "no numpy/astropy"; exit 77; }

"$PY" - <<'PYEOF'
import numpy as np
from astropy.io import fits
def b_n(n):  # Ciotti & Bertin 1999
    return 2*n - 1/3 + 4/(405*n) + 46/(25515*n**2) + 131/(1148175*n**3) - 2194697/(30690717750*n**4)
def cored_sersic(x, y, ib, re, n, rb, q, phi):
    p = np.radians(phi)
    xp = np.cos(p)*x + np.sin(p)*y; yp = -np.sin(p)*x + np.cos(p)*y
    r2 = q*xp**2 + yp**2/q
    i0 = ib*np.exp(b_n(n)*(np.sqrt(2)*rb/re)**(1/n))
    return i0*np.exp(-b_n(n)*((r2 + rb**2)/re**2)**(1/(2*n)))
n, scale = 81, 0.06
off = (np.arange(n) - (n-1)/2)*scale
x, y = np.meshgrid(off, off)
img = cored_sersic(x, y, 0.6, 0.35, 1.4, 0.14, 0.4, -60) + cored_sersic(x, y, 0.12, 2.5, 3.0, 0.3, 0.8, -40)
def write(name, data):
    h = fits.ImageHDU(data, name='KAPPA_STARS')
    for a in (1, 2):
        h.header[f'CRPIX{a}'] = 0.5*(n+1); h.header[f'CRVAL{a}'] = 0.0; h.header[f'CDELT{a}'] = scale
    h.header['PIXSCALE'] = scale; h.header['ZLENS'] = 0.2; h.header['ZSOURCE'] = 2.5
    fits.HDUList([fits.PrimaryHDU(), h]).writeto(name, overwrite=True)
write('light.fits', img)
# The true kappa at the points lens-eval is asked about below.
with open('kappa-truth.txt', 'w') as f:
    for px, py in ((0.0, 0.0), (0.5, 0.3)):
        f.write(f"{cored_sersic(px, py, 0.6, 0.35, 1.4, 0.14, 0.4, -60) + cored_sersic(px, py, 0.12, 2.5, 3.0, 0.3, 0.8, -40)!r}\n")
bad = img.copy(); bad[40, 45] = 0.0
write('zero.fits', bad)
PYEOF

"$SUBLENS_BIN/fit-light" light.fits --components 2 --starts 2 --residuals residuals.fits --report light-report.json -o light.json 2> light.log
cat light.log
grep -q "fit-light: 2 cored Sersics" light.log
"$PY" - <<'PYEOF'
import json
from astropy.io import fits
d = json.load(open('light.json'))
assert d['schema'] == 'sublens/model' and d['version'] == 1
assert d['redshifts'] == {'lens': 0.2, 'source': 2.5}
mass = d['mass']
assert len(mass) == 2
keys = {'type', 'centre', 'q', 'phi', 'intensity', 'effective_radius', 'sersic_index', 'radius_break', 'gamma', 'alpha', 'mass_to_light'}
truth = [(0.6, 0.35, 1.4, 0.4, -60), (0.12, 2.5, 3.0, 0.8, -40)]
for m, t in zip(mass, truth):
    assert set(m) == keys and m['type'] == 'cored_sersic', m
    assert m['gamma'] == 0 and m['alpha'] == 2 and m['mass_to_light'] == 1
    for got, want in zip((m['intensity'], m['effective_radius'], m['sersic_index'], m['q']), t[:4]):
        assert abs(got/want - 1) < 0.01, (m, t)
    assert abs(m['phi'] - t[4]) < 0.5
    assert m['centre'] == mass[0]['centre']
assert set(d) == {'schema', 'version', 'redshifts', 'mass', 'description', 'provenance'}, d.keys()
r = json.load(open('light-report.json'))
assert r['schema'] == 'sublens/fit-light-report' and r['fit']['residuals']['max'] < 1e-3, r['fit']['residuals']
h = fits.open('residuals.fits')
assert [x.name for x in h[1:]] == ['DATA', 'MODEL', 'NORMALISED_RESIDUAL']
assert abs(h['MODEL'].data / h['DATA'].data - 1).max() < 1e-3
print('fit-light ok')
PYEOF

set +e; "$SUBLENS_BIN/fit-light" zero.fits --components 2 --residuals zres.fits -o zero.json 2> err.log; status=$?; set -e
cat err.log
[[ $status -eq 3 ]] || { echo "expected exit 3, got $status"; exit 1; }
grep -q "zero.fits\[KAPPA_STARS\]: non-positive value inside the fitted region" err.log
[[ ! -e zero.json && ! -e zres.fits ]] || { echo "output left behind"; exit 1; }
set +e; "$SUBLENS_BIN/fit-light" light.fits --components 0 -o c.json 2> err.log; status=$?; set -e
[[ $status -eq 2 && ! -e c.json ]] || { echo "expected a usage error"; exit 1; }
# The stellar mass model is a lens the suite reads: lens-eval's kappa is the two true cored
# Sersics' (the fit's residuals are below 1e-3; 1% allowed).
printf '0 0\n0.5 0.3\n' | "$SUBLENS_BIN/lens-eval" --model light.json -o lens.txt
"$PY" "$SUBLENS_ROOT/tests/e2e/helpers/kappa_matches.py" lens.txt kappa-truth.txt 0.01
echo "fit_light e2e: all checks passed"
