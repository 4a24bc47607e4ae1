#!/usr/bin/env bash
# Bad input to galaxy and kappa-map: a clear message, a non-zero exit and no output file.
set -uo pipefail
B="$SUBLENS_BIN"; R="$SUBLENS_ROOT"; PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c "import astropy, numpy" 2>/dev/null || exit 77
fail=0
expect_failure() {  # expect_failure <output> <message fragment (case-sensitive)> <command...>
  local out="$1" fragment="$2"; shift 2
  if "$@" 2>err.txt; then echo "FAIL (exit 0): $*"; fail=1; return; fi
  if [[ -e "$out" ]]; then echo "FAIL (left $out): $*"; fail=1; fi
  if ! grep -qF -- "$fragment" err.txt; then echo "FAIL (message lacks '$fragment'): $(cat err.txt)"; fail=1; fi
}
"$PY" - <<'PYEOF'
import numpy as np
from astropy.io import fits
rng = np.random.default_rng(1)
n = 300
def table(name, drop=None, **change):
    cols = dict(X=rng.normal(size=n), Y=rng.normal(size=n), Z=rng.normal(size=n),
                MASS=np.full(n, 1e5), TYPE=np.where(np.arange(n) % 2, 4, 0).astype(np.int64))
    for k, (i, v) in change.items(): cols[k][i] = v
    if drop: del cols[drop]
    fits.BinTableHDU.from_columns([fits.Column(name=k, format="K" if k == "TYPE" else "D", array=v)
                                   for k, v in cols.items()], name="PARTICLES").writeto(name, overwrite=True)
table("nomass.fits", drop="MASS")
table("nanpos.fits", Y=(17, np.nan))
table("zeromass.fits", MASS=(3, 0.0))
table("badtype.fits", TYPE=(5, 1))
table("good.fits")
PYEOF
P="--projections $R/experiments/projections.json --projection p1 --size 10 --pixel-scale 0.1"
expect_failure o1.fits "missing column MASS" "$B/kappa-map" nomass.fits $P -o o1.fits
expect_failure o2.fits "nanpos.fits[PARTICLES]: non-finite position in row 18" "$B/kappa-map" nanpos.fits $P -o o2.fits
expect_failure o3.fits "zeromass.fits[PARTICLES]: non-positive or non-finite MASS in row 4; got 0" "$B/kappa-map" zeromass.fits $P -o o3.fits
expect_failure o4.fits "badtype.fits[PARTICLES]: unknown TYPE in row 6; got 1" "$B/kappa-map" badtype.fits $P -o o4.fits
expect_failure o5.fits "no direction" "$B/kappa-map" good.fits --line-of-sight 0,0,0 -o o5.fits
expect_failure o6.fits "fewer particles" "$B/kappa-map" good.fits $P --dark-neighbours 200 -o o6.fits
expect_failure o7.fits "unknown projection" "$B/kappa-map" good.fits --projections "$R/experiments/projections.json" --projection p9 -o o7.fits
expect_failure o8.fits "FITS" "$B/kappa-map" "$R/experiments/galaxy.json" $P -o o8.fits
"$B/kappa-map" good.fits $P -o fine.fits -q || { echo "FAIL: good table refused"; fail=1; }
expect_failure o11.fits "no PARTICLES" "$B/kappa-map" fine.fits $P -o o11.fits
expect_failure o9.fits "particle mass" "$B/galaxy" --model "$R/experiments/galaxy.json" --particle-mass -1 -o o9.fits
echo '{"schema": "sublens.galaxy", "version": 1, "components": [{"species": "gas", "mass_msun": 1, "sigma_kpc": [1,1,1]}]}' > badmodel.json
expect_failure o10.fits "unknown species" "$B/galaxy" --model badmodel.json -o o10.fits
exit $fail
