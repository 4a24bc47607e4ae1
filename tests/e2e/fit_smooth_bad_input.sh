#!/usr/bin/env bash
# fit-smooth refuses bad input (issue 6, "Bad input") before it writes anything: a missing or
# non-FITS dataset, a dataset without its NOISE HDU, a noise map with a zero or a NaN, a mask
# radius that leaves no pixels, a dataset MASK outside the mask circle, a pipeline with an
# unknown profile name or a prior with lower >= upper, a --stellar file that is not fit-light's model (even for eBPL, which does not use it), and
# --external-priors of another schema. Each: one error line naming the file and field or option
# and what was expected, a non-zero exit, no output folder.
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 5 -q -o data.fits --truth truth.json \
  || fail "simulate"

source "$SUBLENS_ROOT/tests/e2e/helpers/expect_tool_error.sh"
expect_error() { local name="$1" pattern="$2"; shift 2; expect_tool_error "$name" "$pattern" fit-smooth "$@"; }

# Datasets with one thing wrong, made from the good one.
"$py" - <<'PY' || fail "bad datasets"
from astropy.io import fits
import numpy as np
good = fits.open("data.fits")
fits.HDUList([h for h in good if h.name != "NOISE"]).writeto("no-noise.fits")
for name, value in (("zero-noise.fits", 0.0), ("nan-noise.fits", np.nan)):
    hdus = fits.HDUList([h.copy() for h in good])
    noise = hdus["NOISE"].data.copy()
    noise[3, 4] = value
    hdus["NOISE"].data = noise
    hdus.writeto(name)
PY
echo "not a FITS file" > text.fits
expect_error missing 'missing.fits: no such file' missing.fits --pipeline "$ref/pipeline.json"
expect_error not-fits 'text.fits: cannot open as FITS' text.fits --pipeline "$ref/pipeline.json"
expect_error no-noise 'no-noise.fits.*NOISE' no-noise.fits --pipeline "$ref/pipeline.json"
expect_error zero-noise 'zero-noise.fits\[NOISE\]: noise map must be finite and positive; got 0' zero-noise.fits \
  --pipeline "$ref/pipeline.json"
expect_error nan-noise 'nan-noise.fits\[NOISE\]: noise map must be finite and positive; got nan' nan-noise.fits \
  --pipeline "$ref/pipeline.json"

# Pipelines with one thing wrong.
"$py" - "$ref/pipeline.json" <<'PY' || fail "bad pipelines"
import json, sys
good = json.load(open(sys.argv[1]))
def variant(name, change):
    p = json.loads(json.dumps(good))
    change(p)
    json.dump(p, open(name, "w"), indent=1)
variant("tiny-mask.json", lambda p: p["likelihood"].update(mask_radius=0.001))
variant("unknown-profile.json", lambda p: p["searches"][0]["model"]["mass"][0].update(type="sie_typo"))
def inverted(p):
    e1 = p["searches"][0]["model"]["mass"][0]["e1"]
    e1["uniform"] = [e1["uniform"][1], e1["uniform"][0]]
variant("inverted-prior.json", inverted)
PY
expect_error mask 'tiny-mask.json\[likelihood.mask_radius\]: the mask leaves no pixel of data.fits; got 0.001' data.fits --pipeline tiny-mask.json
expect_error unknown-profile 'unknown-profile.json\[searches.smooth.model.mass\[0\].type\]: unknown profile type; got "sie_typo"' data.fits --pipeline unknown-profile.json
expect_error inverted-prior 'inverted-prior.json\[searches.smooth.model.mass\[0\].e1\]: uniform prior limits are not an increasing' data.fits --pipeline inverted-prior.json

# Side inputs of the wrong kind.
expect_error stellar-schema 'truth.json\[schema\].*sublens/model' data.fits --pipeline "$ref/pipeline.json" \
  --stellar truth.json
echo 'garbage{' > garbage.json
expect_error stellar-json 'garbage.json: not valid JSON' data.fits --pipeline "$ref/pipeline.json" --stellar garbage.json
expect_error external-schema 'truth.json\[schema\].*sublens/result' data.fits --pipeline "$ref/pipeline.json" \
  --external-priors truth.json
# A mask radius that covers pixels, but none of the dataset's MASK: the MASK is named.
"$py" - <<'PY' || fail "masked dataset"
from astropy.io import fits
import numpy as np
hdus = fits.open("data.fits")
mask = np.zeros(hdus["DATA"].data.shape, dtype=np.int16)
mask[0, 0] = 1  # a corner pixel, outside every mask circle the pipeline draws
hdus.append(fits.ImageHDU(mask, name="MASK"))
hdus.writeto("corner-mask.fits")
PY
expect_error corner-mask "corner-mask.fits\[MASK\]: the dataset's MASK shares no pixel with the circle of .*pipeline.json\[likelihood.mask_radius\]" \
  corner-mask.fits --pipeline "$ref/pipeline.json"
exit 0
