#!/usr/bin/env bash
# simulate: Table 1 settings on an analytic lens (sie + shear) and a subhalo; the dataset FITS
# holds DATA, NOISE, PSF, NOISELESS, CENTRAL with the keywords; truth.json reports S/N 80 and
# the Einstein radius; same seed = same file content, '-o -' pipes the same dataset; bad
# input gives one line naming file and key, a non-zero exit and no output.
set -uo pipefail
bin="$SUBLENS_BIN"
root="$SUBLENS_ROOT"
python="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > lens.json <<'JSON'
{"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
 "mass": [{"type": "sie", "centre": [0.0, 0.0], "q": 1.0, "phi": 0, "einstein_radius": 0.85},
          {"type": "shear", "gamma1": 0.02, "gamma2": -0.01}]}
JSON
settings="$root/experiments/simulate/table1.json"
if ! "$bin/simulate" --lens lens.json --settings "$settings" --seed 11 -q -o data.fits --truth truth.json 2> err.txt; then
  cat err.txt; fail "simulate failed"
fi
"$python" - <<'PY' || fail "dataset or truth content"
import json, math
from astropy.io import fits
truth = json.load(open("truth.json"))
assert truth["schema"] == "sublens/simulation-truth" and truth["version"] == 1
assert abs(truth["peak"]["snr_expected"] - 80) < 1e-8, truth["peak"]
assert abs(truth["peak"]["snr_realised"] - 80) < 6, truth["peak"]
# SIS + shear: mean convergence 1 inside 0.85" (the shear averages out on the circle).
assert abs(truth["einstein_radius"]["value"] - 0.85) < 1e-6, truth["einstein_radius"]
assert truth["provenance"]["seed"] == 11
assert truth["model"]["source"][0]["type"] == "cored_sersic"
assert truth["settings"]["psf"]["sigma"] == 0.05 and truth["settings"]["noise"]["exposure_time"] == 8000
with fits.open("data.fits") as f:
    names = [h.name for h in f]
    for name in ("DATA", "NOISE", "PSF", "NOISELESS", "CENTRAL"):
        assert name in names, names
    h = f["DATA"].header
    assert h["PIXSCALE"] == 0.05 and h["EXPTIME"] == 8000 and h["ZLENS"] == 0.2 and h["ZSOURCE"] == 2.5
    data, noise, clean, psf, central = (f[n].data for n in ("DATA", "NOISE", "NOISELESS", "PSF", "CENTRAL"))
    assert psf.shape == (9, 9) and abs(psf.sum() - 1) < 1e-12
    ny, nx = data.shape
    assert nx == ny and nx % 2 == 0 and nx * 0.05 >= 2 * 2.5
    peak = clean.max()
    assert abs(peak * 8000 / math.sqrt((peak + 0.1) * 8000) - 80) < 1e-8
    # Noise far from the arcs is the sky's: sqrt(0.1 * 8000) / 8000 within Poisson scatter.
    corner = noise[:5, :5]
    assert abs(corner.mean() / (math.sqrt(800) / 8000) - 1) < 0.02, corner.mean()
    inside = central.astype(bool)
    assert inside.sum() > 0 and (noise[inside] > 1e3 * math.sqrt(800) / 8000).all()
PY
# Determinism: the same seed gives the same DATA; a pipe gives the same dataset.
"$bin/simulate" --lens lens.json --settings "$settings" --seed 11 -q -o - --truth truth2.json > piped.fits || fail "-o -"
"$bin/simulate" --lens lens.json --settings "$settings" --seed 12 -q -o other.fits --truth truth3.json || fail "seed 12"
"$python" - <<'PY' || fail "determinism"
import numpy as np
from astropy.io import fits
a, b, c = (fits.getdata(n, "DATA") for n in ("data.fits", "piped.fits", "other.fits"))
assert np.array_equal(a, b), "same seed, different data"
assert not np.array_equal(a, c), "different seeds, same data"
PY
# A subhalo from the datasets file (Table 1's projection 1 position).
"$bin/simulate" --lens lens.json --settings "$settings" --datasets "$root/experiments/datasets.json" \
  --projection p1 --dataset m5e9 --seed 11 -q -o sub.fits --truth sub-truth.json 2> err.txt || { cat err.txt; fail "subhalo"; }
"$python" - <<'PY' || fail "subhalo content"
import json
import numpy as np
from astropy.io import fits
truth = json.load(open("sub-truth.json"))
sub = [m for m in truth["model"]["mass"] if m["type"] == "nfw_m200"]
assert len(sub) == 1 and sub[0]["centre"] == [0.81, 0.12] and sub[0]["m200"] == 5e9, sub
a, b = fits.getdata("data.fits", "NOISELESS"), fits.getdata("sub.fits", "NOISELESS")
assert a.shape == b.shape and not np.array_equal(a, b)
PY

expect_error() {  # $1 = expected text, $2 = output that must not exist, rest = command
  local want="$1" out="$2"; shift 2
  "$@" 2> err.txt > /dev/null && fail "no error for: $*"
  [[ "$(wc -l < err.txt)" -eq 1 ]] || { cat err.txt; fail "error is not one line"; }
  grep -qF -- "$want" err.txt || { cat err.txt; fail "error does not say '$want'"; }
  [[ ! -e "$out" ]] || fail "output $out left behind"
}
expect_error "--psf-sigma: must be > 0; got 0" bad1.fits "$bin/simulate" --lens lens.json --psf-sigma 0 -o bad1.fits --truth bad1.json
[[ ! -e bad1.json ]] || fail "truth left behind"
sed 's/"q": 1.0/"q": 0/' lens.json > q0.json
expect_error "q0.json[mass[0].q]" bad2.fits "$bin/simulate" --lens q0.json -o bad2.fits --truth bad2.json
sed 's/"sie"/"sie_typo"/' lens.json > type.json
expect_error "type.json[mass[0].type]: unknown profile type" bad3.fits "$bin/simulate" --lens type.json -o bad3.fits --truth bad3.json
"$python" -c "
import json; s = json.load(open('$settings')); s['psf']['sigma'] = -0.05; json.dump(s, open('badsettings.json', 'w'))"
expect_error "badsettings.json[psf.sigma]" bad4.fits "$bin/simulate" --lens lens.json --settings badsettings.json -o bad4.fits --truth bad4.json
"$python" -c "
import json; s = json.load(open('$settings')); s['source']['q'] = 1.2; json.dump(s, open('badsource.json', 'w'))"
expect_error "badsource.json[source.q]" bad5.fits "$bin/simulate" --lens lens.json --settings badsource.json -o bad5.fits --truth bad5.json
expect_error "--projection" bad6.fits "$bin/simulate" --lens lens.json --datasets "$root/experiments/datasets.json" --dataset m5e9 -o bad6.fits --truth bad6.json
expect_error "datasets.json[projections.p9]" bad7.fits "$bin/simulate" --lens lens.json --datasets "$root/experiments/datasets.json" --projection p9 --dataset m5e9 -o bad7.fits --truth bad7.json
exit 0
