#!/usr/bin/env bash
# convert_eagle.py on a small synthetic EAGLE-style snapshot (h5py): units from the dataset
# attributes, SUBFIND selection, MassTable for dark matter; the table then feeds kappa-map.
set -euo pipefail
B="$SUBLENS_BIN"; R="$SUBLENS_ROOT"; PY="${PYTHON:-/usr/bin/python3}"
"$PY" -c "import h5py, astropy, numpy" 2>/dev/null || exit 77
"$PY" - <<'PYEOF'
import h5py, numpy as np
rng = np.random.default_rng(3)
h, a = 0.6777, 1.0
with h5py.File("snap.hdf5", "w") as f:
    hd = f.create_group("Header")
    hd.attrs["HubbleParam"] = h; hd.attrs["Time"] = a
    hd.attrs["MassTable"] = np.array([0, 8.3e4 * h / 1e10, 0, 0, 0, 0])
    centre = np.array([10.0, 20.0, 30.0])  # comoving Mpc/h
    for pt, n, sigma_kpc in ((1, 3000, 30.0), (4, 1000, 3.0)):
        g = f.create_group(f"PartType{pt}")
        xyz = centre + rng.normal(size=(n, 3)) * sigma_kpc / 1e3 * h
        c = g.create_dataset("Coordinates", data=xyz)
        c.attrs["CGSConversionFactor"] = 3.085678e24; c.attrs["h-scale-exponent"] = -1.0; c.attrs["aexp-scale-exponent"] = 1.0
        group = np.where(np.arange(n) % 10 == 0, 7, 129)       # 10% in another group
        sub = np.where(np.arange(n) % 10 == 1, 3, 0)            # 10% in a subhalo
        g.create_dataset("GroupNumber", data=group); g.create_dataset("SubGroupNumber", data=sub)
        if pt == 4:
            m = g.create_dataset("Masses", data=np.full(n, 1.07e5 * h / 1e10))
            m.attrs["CGSConversionFactor"] = 1.989e43; m.attrs["h-scale-exponent"] = -1.0; m.attrs["aexp-scale-exponent"] = 0.0
PYEOF
"$PY" "$R/tools/convert-eagle/convert_eagle.py" snap.hdf5 --group 129 -o particles.fits 2>/dev/null
"$PY" - <<'PYEOF'
import numpy as np
from astropy.io import fits
t = fits.open("particles.fits")["PARTICLES"].data
stars, dark = t[t["TYPE"] == 4], t[t["TYPE"] == 0]
assert len(stars) == 800 and len(dark) == 2400, (len(stars), len(dark))
assert np.allclose(stars["MASS"], 1.07e5, rtol=2e-3) and np.allclose(dark["MASS"], 8.3e4, rtol=2e-3)
for axis in "XYZ":
    assert abs(np.mean(stars[axis])) < 0.5 and abs(np.std(stars[axis]) - 3.0) < 0.3, axis
print("ok")
PYEOF
# The converted table's mass reaches the map: on a 20" field, which holds every star, the
# stars' kappa summed times the pixel area and Sigma_crit is their mass (measured 1e-6).
"$B/kappa-map" particles.fits --line-of-sight 0,0,1 --size 100 --pixel-scale 0.2 -o k.fits -q
"$PY" - <<'PYEOF'
import numpy as np
from astropy.io import fits
k = fits.open("k.fits"); h = k["KAPPA_STARS"].header
t = fits.open("particles.fits")["PARTICLES"].data
mapped = k["KAPPA_STARS"].data.sum() * (h["CDELT1"] * h["KPCARCS"]) ** 2 * h["SIGCRIT"]
stars = t["MASS"][t["TYPE"] == 4].sum()
assert abs(mapped / stars - 1) < 1e-4, (mapped, stars)
PYEOF
# --centre is in the units of the files' Coordinates: here physical kpc by their attributes.
"$PY" - <<'PYEOF'
import h5py, numpy as np
rng = np.random.default_rng(4)
with h5py.File("kpc.hdf5", "w") as f:
    hd = f.create_group("Header")
    hd.attrs["HubbleParam"] = 0.6777; hd.attrs["Time"] = 0.8
    hd.attrs["MassTable"] = np.zeros(6)
    g = f.create_group("PartType4")
    c = g.create_dataset("Coordinates", data=np.array([500.0, 600.0, 700.0]) + rng.normal(size=(2000, 3)) * 3.0)
    c.attrs["CGSConversionFactor"] = 3.0856775814913673e21; c.attrs["h-scale-exponent"] = 0.0; c.attrs["aexp-scale-exponent"] = 0.0
    g.create_dataset("GroupNumber", data=np.ones(2000, int)); g.create_dataset("SubGroupNumber", data=np.zeros(2000, int))
    m = g.create_dataset("Masses", data=np.full(2000, 1e5))
    m.attrs["CGSConversionFactor"] = 1.988409870698051e33; m.attrs["h-scale-exponent"] = 0.0; m.attrs["aexp-scale-exponent"] = 0.0
PYEOF
"$PY" "$R/tools/convert-eagle/convert_eagle.py" kpc.hdf5 --group 1 --centre 500,600,700 -o kpc.fits 2>/dev/null
"$PY" -c '
import numpy as np
from astropy.io import fits
t = fits.open("kpc.fits")["PARTICLES"].data
for axis in "XYZ":
    assert abs(np.mean(t[axis])) < 0.3 and abs(np.std(t[axis]) - 3.0) < 0.3, (axis, np.mean(t[axis]))
assert np.allclose(t["MASS"], 1e5)
'
if "$PY" "$R/tools/convert-eagle/convert_eagle.py" snap.hdf5 --group 999 -o none.fits 2>/dev/null; then exit 1; fi
test ! -e none.fits
