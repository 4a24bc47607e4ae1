#!/usr/bin/env python3
"""Convert an EAGLE-style HDF5 snapshot (dark matter PartType1, stars PartType4) into the
sublens particle table: FITS binary table PARTICLES with X, Y, Z [kpc, physical, centred],
MASS [Msun], TYPE (0 dark matter, 4 stars) -- DESIGN.md section 4.

Selection: particles of one SUBFIND group and subgroup (GroupNumber, SubGroupNumber datasets,
as EAGLE's particle-data files carry; the paper used the main halo only, subgroup 0, so that
no subhaloes are in the particle data). Centre: --centre x,y,z (same units as the file's
Coordinates) or, by default, the shrinking-sphere centre of the stars.

Units follow each dataset's attributes (CGSConversionFactor, h-scale-exponent,
aexp-scale-exponent) with Header/HubbleParam and Header/Time; without them EAGLE's defaults
are assumed (comoving Mpc/h and 1e10 Msun/h). Dark-matter particles without a Masses
dataset take Header/MassTable[1].

Usage:
  convert_eagle.py snap_028_z000p000.0.hdf5 [more files ...] --group 129 [--subgroup 0]
                   [--centre x,y,z] [--radius-kpc 1000] -o particles.fits
"""
import argparse
import os
import sys
import tempfile

import numpy as np

CM_PER_KPC = 3.0856775814913673e21
GRAM_PER_MSUN = 1.988409870698051e33
TYPES = {1: 0, 4: 4}  # EAGLE PartType -> sublens TYPE


def fail(message):
    print(f"convert_eagle: {message}", file=sys.stderr)
    sys.exit(1)


def unit_factor(dataset, header, cgs_per_unit, default_cgs, default_h_exp, default_a_exp):
    """What multiplies the dataset's values to give the requested physical unit (cgs_per_unit:
    cm per kpc or g per Msun), from its attributes (EAGLE's defaults without them)."""
    attrs = dataset.attrs
    h, a = float(header.attrs["HubbleParam"]), float(header.attrs["Time"])
    cgs = float(attrs.get("CGSConversionFactor", default_cgs))
    h_exp = float(attrs.get("h-scale-exponent", default_h_exp))
    a_exp = float(attrs.get("aexp-scale-exponent", default_a_exp))
    return cgs * h**h_exp * a**a_exp / cgs_per_unit


def physical(dataset, header, *unit):
    return np.asarray(dataset[...], dtype=np.float64) * unit_factor(dataset, header, *unit)


COORDINATES_UNIT = (CM_PER_KPC, 3.085678e24, -1.0, 1.0)  # kpc; default comoving Mpc/h


def read_type(files, part_type, group, subgroup):
    positions, masses = [], []
    for handle in files:
        name = f"PartType{part_type}"
        if name not in handle:
            continue
        block = handle[name]
        for needed in ("Coordinates", "GroupNumber", "SubGroupNumber"):
            if needed not in block:
                fail(f"{handle.filename}[{name}/{needed}]: missing dataset; expected EAGLE particle data with SUBFIND membership")
        header = handle["Header"]
        chosen = (block["GroupNumber"][...] == group) & (block["SubGroupNumber"][...] == subgroup)
        if not chosen.any():
            continue
        xyz = physical(block["Coordinates"], header, *COORDINATES_UNIT)[chosen]
        if "Masses" in block:
            m = physical(block["Masses"], header, GRAM_PER_MSUN, 1.989e43, -1.0, 0.0)[chosen]
        else:
            table = header.attrs["MassTable"]
            h = float(header.attrs["HubbleParam"])
            m = np.full(chosen.sum(), float(table[part_type]) * 1.989e43 / h / GRAM_PER_MSUN)
        positions.append(xyz)
        masses.append(m)
    if not positions:
        return np.zeros((0, 3)), np.zeros(0)
    return np.concatenate(positions), np.concatenate(masses)


def shrinking_sphere(xyz, mass, start_radius, stop_count=1000):
    centre = np.average(xyz, axis=0, weights=mass)
    radius = start_radius
    while True:
        inside = np.sum((xyz - centre) ** 2, axis=1) < radius**2
        if inside.sum() < stop_count:
            return centre
        centre = np.average(xyz[inside], axis=0, weights=mass[inside])
        radius *= 0.9


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("snapshot", nargs="+", help="HDF5 file(s) of one snapshot")
    parser.add_argument("--group", type=int, required=True, help="SUBFIND GroupNumber (FoF group)")
    parser.add_argument("--subgroup", type=int, default=0, help="SubGroupNumber (0: the main halo)")
    parser.add_argument("--centre", help="x,y,z in the file's coordinate units (default: shrinking sphere on the stars)")
    parser.add_argument("--radius-kpc", type=float, default=0.0, help="keep particles within this radius of the centre (0: all)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    try:
        import h5py
    except ImportError:
        fail("needs h5py (Debian: apt-get install python3-h5py)")
    from astropy.io import fits

    files = []
    for path in args.snapshot:
        try:
            files.append(h5py.File(path, "r"))
        except OSError as error:
            fail(f"{path}: cannot open as HDF5; got {error}")
    columns = {"X": [], "Y": [], "Z": [], "MASS": [], "TYPE": []}
    per_type = {}
    for part_type, code in TYPES.items():
        xyz, m = read_type(files, part_type, args.group, args.subgroup)
        per_type[code] = (xyz, m)
    stars_xyz, stars_m = per_type[4]
    dark_xyz, dark_m = per_type[0]
    if len(stars_m) + len(dark_m) == 0:
        fail(f"group {args.group} subgroup {args.subgroup}: no PartType1 or PartType4 particles selected")
    if args.centre:
        try:
            given = np.array([float(v) for v in args.centre.split(",")])
        except ValueError:
            given = np.zeros(0)
        if given.size != 3:
            fail(f"--centre: got {args.centre!r}; expected x,y,z")
        # In the units of the files' Coordinates (their attributes; comoving Mpc/h without them).
        coordinates = next((f[f"PartType{t}"]["Coordinates"] for f in files for t in (4, 1)
                            if f"PartType{t}" in f and "Coordinates" in f[f"PartType{t}"]), None)
        centre = given * unit_factor(coordinates, files[0]["Header"], *COORDINATES_UNIT)
    else:
        reference_xyz, reference_m = (stars_xyz, stars_m) if len(stars_m) else (dark_xyz, dark_m)
        centre = shrinking_sphere(reference_xyz, reference_m, start_radius=np.ptp(reference_xyz, axis=0).max())
    for code, (xyz, m) in per_type.items():
        if len(m) == 0:
            continue
        xyz = xyz - centre
        keep = np.ones(len(m), bool) if args.radius_kpc <= 0 else np.sum(xyz**2, axis=1) < args.radius_kpc**2
        for i, axis in enumerate("XYZ"):
            columns[axis].append(xyz[keep, i])
        columns["MASS"].append(m[keep])
        columns["TYPE"].append(np.full(keep.sum(), code, dtype=np.int64))
    data = {k: np.concatenate(v) for k, v in columns.items()}
    if not np.all(np.isfinite(data["X"]) & np.isfinite(data["Y"]) & np.isfinite(data["Z"])):
        fail("non-finite coordinates in the selection")
    if not np.all(data["MASS"] > 0):
        fail("non-positive masses in the selection")
    table = fits.BinTableHDU.from_columns([
        fits.Column(name="X", format="D", unit="kpc", array=data["X"]),
        fits.Column(name="Y", format="D", unit="kpc", array=data["Y"]),
        fits.Column(name="Z", format="D", unit="kpc", array=data["Z"]),
        fits.Column(name="MASS", format="D", unit="Msun", array=data["MASS"]),
        fits.Column(name="TYPE", format="K", array=data["TYPE"]),
    ], name="PARTICLES")
    table.header["NDARK"] = (int(np.sum(data["TYPE"] == 0)), "dark-matter particles (TYPE 0)")
    table.header["NSTAR"] = (int(np.sum(data["TYPE"] == 4)), "star particles (TYPE 4)")
    primary = fits.PrimaryHDU()
    primary.header["TOOL"] = "convert_eagle.py"
    primary.header["GROUPNR"] = args.group
    primary.header["SUBGRPNR"] = args.subgroup
    for i, path in enumerate(args.snapshot[:50]):
        primary.header[f"HIERARCH INPUT{i}"] = os.path.basename(path)[:60]
    target = args.output
    folder = os.path.dirname(os.path.abspath(target))
    handle, temporary = tempfile.mkstemp(dir=folder, suffix=".fits.tmp")
    os.close(handle)
    try:
        fits.HDUList([primary, table]).writeto(temporary, overwrite=True)
        os.replace(temporary, target)  # never a partial file
    finally:
        if os.path.exists(temporary):
            os.remove(temporary)
    print(f"convert_eagle: {len(data['MASS'])} particles ({table.header['NSTAR']} stars) -> {target}", file=sys.stderr)


if __name__ == "__main__":
    main()
