#!/usr/bin/env bash
# mge-fit end to end: the reference galaxy's exact stellar projection (a fine and a coarse
# map, made here with numpy/astropy) -> an mge lens model within 5%; bad maps -> clear
# errors, the documented exit codes and no output.
set -euo pipefail
PY="${PYTHON:-/usr/bin/python3}"
SHARED="${SUBLENS_SHARED:-$SUBLENS_ROOT/../shared}"
[[ -f "$SHARED/reference/galaxy-model.json" ]] || { echo "FAIL: no shared reference galaxy at $SHARED/reference (the clone must sit beside shared/)" >&2; exit 1; }
"$PY" -c 'import numpy, astropy' 2>/dev/null || { echo "no numpy/astropy"; exit 77; }

"$PY" - "$SHARED/reference/galaxy-model.json" <<'PYEOF'
import json, sys, numpy as np
from astropy.io import fits
comps = json.load(open(sys.argv[1]))['projected_components']['proj1_pointy']
def kappa(x, y, species):
    k = np.zeros_like(x)
    for c in comps:
        if c['species'] != species: continue
        q, s, p = c['axis_ratio'], c['sigma_major_arcsec'], np.radians(c['pa_deg'])
        xp = np.cos(p)*x + np.sin(p)*y; yp = -np.sin(p)*x + np.cos(p)*y
        k += c['kappa0']*np.exp(-0.5*(xp**2/s**2 + yp**2/(q*s)**2))
    return k
def write(name, scale, n, edit=None):
    off = (np.arange(n) - (n-1)/2)*scale
    x, y = np.meshgrid(off, off)
    hdus = [fits.PrimaryHDU()]
    for ext, sp in [('KAPPA_STARS', 'stars'), ('KAPPA_DARK', 'dm')]:
        data = kappa(x, y, sp)
        if edit: edit(data)
        h = fits.ImageHDU(data, name=ext)
        for a in (1, 2):
            h.header[f'CRPIX{a}'] = 0.5*(n+1); h.header[f'CRVAL{a}'] = 0.0; h.header[f'CDELT{a}'] = scale
        h.header['PIXSCALE'] = scale; h.header['ZLENS'] = 0.2; h.header['ZSOURCE'] = 2.5
        hdus.append(h)
    fits.HDUList(hdus).writeto(name, overwrite=True)
write('fine.fits', 0.1, 121)
with open('kappa-truth.txt', 'w') as f:  # the stars' true kappa where lens-eval is asked below
    for px, py in ((0.0, 0.0), (0.5, 0.3)):
        f.write(f"{float(kappa(np.array(px), np.array(py), 'stars'))!r}\n")
write('coarse.fits', 1.0, 101)
def nan(d): d[60, 61] = np.nan
def negative(d): d[62, 58] = -0.01
write('nan.fits', 0.1, 121, nan)
write('negative.fits', 0.1, 121, negative)
PYEOF

"$SUBLENS_BIN/mge-fit" fine.fits coarse.fits --hdu KAPPA_STARS --gaussians 10 --report stars-report.json -o stars.json 2> stars.log
cat stars.log
grep -q "relative error within 50 arcsec" stars.log
"$PY" - <<'PYEOF'
import json
d = json.load(open('stars.json'))
assert d['schema'] == 'sublens/model' and d['version'] == 1, d['schema']
assert d['redshifts'] == {'lens': 0.2, 'source': 2.5}, d['redshifts']
m = d['mass'][0]
assert m['type'] == 'mge' and set(m) == {'type', 'centre', 'gaussians'}, m.keys()
assert 5 <= len(m['gaussians']) <= 10
for g in m['gaussians']:
    assert set(g) == {'kappa0', 'sigma', 'q', 'phi'} and 0 < g['q'] <= 1 and -90 < g['phi'] <= 90
assert set(d) == {'schema', 'version', 'redshifts', 'mass', 'description', 'provenance'}, d.keys()
assert 'relative error' in d['description']
r = json.load(open('stars-report.json'))
assert r['schema'] == 'sublens/mge-fit-report' and r['version'] == 1
err = r['fit']['relative_error']['cells']
assert err['max'] < 0.05 and err['median'] < 0.01, err
assert d['provenance']['tool'] == 'mge-fit' and len(d['provenance']['inputs']) == 2
print('stars ok:', len(m['gaussians']), 'Gaussians, max error', err['max'])
PYEOF

# Map file[HDU] syntax, stdout output, fixed centre.
"$SUBLENS_BIN/mge-fit" 'fine.fits[KAPPA_DARK]' --gaussians 4 --fix-centre --centre 0,0 -q --report dark-report.json -o - > dark.json 2>/dev/null
"$PY" -c "import json; d = json.load(open('dark.json')); assert d['mass'][0]['centre'] == [0.0, 0.0]; assert json.load(open('dark-report.json'))['fit']['maps'] == ['fine.fits[KAPPA_DARK]']"
# The model is directly a lens: lens-eval's kappa is the reference galaxy's stars' within the
# fit's 5%.
printf '0 0\n0.5 0.3\n' | "$SUBLENS_BIN/lens-eval" --model stars.json -o lens.txt
"$PY" "$SUBLENS_ROOT/tests/e2e/helpers/kappa_matches.py" lens.txt kappa-truth.txt 0.05

# Bad input: a clear message, the documented exit code, no output.
expect_fail() {  # code, output, args...
  local code=$1 out=$2; shift 2
  set +e; "$SUBLENS_BIN/mge-fit" "$@" -o "$out" 2> err.log; local status=$?; set -e
  cat err.log
  [[ $status -eq $code ]] || { echo "expected exit $code, got $status: $*"; exit 1; }
  [[ ! -e "$out" ]] || { echo "output left behind: $out"; exit 1; }
  ls | grep -q "$out.tmp" && { echo "temporary file left behind"; exit 1; } || true
}
expect_fail 3 nan.json nan.fits --gaussians 3
grep -q "nan.fits\[KAPPA_STARS\]: non-finite pixel value" err.log
expect_fail 3 negative.json negative.fits --gaussians 3
grep -q "negative value inside the fitted region" err.log
expect_fail 3 nohdu.json fine.fits --hdu KAPPA --gaussians 3
grep -q "no such image extension" err.log
expect_fail 1 badcount.json fine.fits --gaussians many
grep -q "not a number of Gaussians" err.log
expect_fail 1 missing.json no-such-file.fits
grep -qF "mge-fit: no-such-file.fits: no such file" err.log
expect_fail 1 radius.json fine.fits --max-radius 100 --gaussians 3
grep -q "beyond the maps" err.log
echo "mge_fit e2e: all checks passed"
