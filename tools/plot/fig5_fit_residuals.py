#!/usr/bin/env python3
"""Fig. 5 / Fig. 10 of He et al. 2022: data, best-fitting model and normalised residuals of a fit.

One row per fit: the dataset's DATA, the fit's MODEL and NORMALISED_RESIDUAL ((data - model) / noise),
with the pixels left out of the fit (MASK = 0) greyed and the central-image region (the dataset's CENTRAL
extension, whose noise simulate inflated) outlined in cyan. The row title gives the fit's chi^2 per pixel
when the result JSON is passed.

Inputs (formats of the suite):
  dataset FITS       lib/imaging/dataset.hpp: DATA, NOISE, PSF, optional MASK, NOISELESS, CENTRAL
  DIR/<search>.fit.fits  lib/pipeline/search.cpp: MODEL, RESIDUAL, NORMALISED_RESIDUAL, MASK
  DIR/<search>.json  "sublens/result" v1 (fit.chi_squared_per_pixel)

Usage: fig5_fit_residuals.py --data data.fits --fit "ebpl=fit/main.fit.fits" [--result ebpl=fit/main.json]
           [--smooth "ebpl=fit/smooth.json" (its last search's fit and result)]
           [--fit label=other.fit.fits --data-for label=other-data.fits] [--half-width 2.5] -o fig5.png
"""
import argparse
import json
import sys

import numpy as np
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs


def fail(message):
    sys.exit(f"fig5_fit_residuals: {message}")


def labelled(items, option):
    out = {}
    for item in items or []:
        name, sep, path = item.partition("=")
        if not sep:
            name, path = path_label(item), item
        if not path:
            fail(f"{option}: expected label=file; got {item!r}")
        out[name] = path
    return out


def path_label(path):
    name = path.rsplit("/", 1)[-1]
    for suffix in (".fit.fits", ".fits", ".json"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


def read_image(path, extension, required=True):
    from astropy.io import fits
    try:
        with fits.open(path) as f:
            if extension not in f:
                if required:
                    fail(f"{path}[{extension}]: missing extension; expected one of {[h.name for h in f]}")
                return None, None
            hdu = f[extension]
            if hdu.data is None or hdu.data.ndim != 2:
                fail(f"{path}[{extension}]: not a 2-d image; got {None if hdu.data is None else hdu.data.shape}")
            scale = hdu.header.get("CDELT1", hdu.header.get("PIXSCALE"))
            if scale is None and "DATA" in f:
                scale = f["DATA"].header.get("PIXSCALE", f[0].header.get("PIXSCALE"))
            return np.asarray(hdu.data, dtype=float), scale
    except OSError as error:
        fail(f"{path}: cannot read FITS ({error})")


def extent_of(image, scale):
    # Pixel centres are symmetric about the image centre (lib/io/fits.cpp: CRPIX = (n+1)/2, CRVAL = 0).
    ny, nx = image.shape
    return [-nx / 2 * scale, nx / 2 * scale, -ny / 2 * scale, ny / 2 * scale]


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as error:
        fail(f"{path}: cannot read JSON ({error})")


def chi2_of(path):
    result = load_json(path)
    if result.get("schema") != "sublens/result":
        fail(f"{path}[schema]: not a fit result; got {result.get('schema')!r}; expected 'sublens/result'")
    try:
        return float(result["fit"]["chi_squared_per_pixel"])
    except (KeyError, TypeError, ValueError):
        fail(f"{path}[fit.chi_squared_per_pixel]: missing or not a number")


def last_search_files(path):
    """(fit FITS, result JSON) of the search a fit-smooth smooth.json names ("search"), beside it."""
    import os
    smooth = load_json(path)
    search = smooth.get("search") if isinstance(smooth, dict) else None
    if not isinstance(search, str) or not search:
        fail(f"{path}[search]: expected the name of the chain's last search; got {search!r}")
    folder = os.path.dirname(path)
    return os.path.join(folder, search + ".fit.fits"), os.path.join(folder, search + ".json")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--data", required=True, help="dataset FITS of every fit (unless --data-for)")
    parser.add_argument("--fit", action="append", default=[], help="[label=]DIR/<search>.fit.fits; repeat")
    parser.add_argument("--smooth", action="append", default=[],
                        help="label=DIR/smooth.json: the fit of its last search (DIR/<search>.fit.fits, with the "
                             "chi^2 of DIR/<search>.json), as --fit and --result together")
    parser.add_argument("--data-for", action="append", help="label=dataset.fits for a fit of another dataset")
    parser.add_argument("--result", action="append", help="label=DIR/<search>.json for the chi^2 in the title")
    parser.add_argument("--half-width", type=float, default=None, help="arcsec shown either side of the centre")
    parser.add_argument("--residual-range", type=float, default=3.0, help="colour range of the residuals, sigma")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()

    fits_ = labelled(args.fit, "--fit")
    data_for = labelled(args.data_for, "--data-for")
    results = labelled(args.result, "--result")
    for label, path in labelled(args.smooth, "--smooth").items():
        if label in fits_:
            fail(f"--smooth: label {label!r} is also a --fit; expected one of them per label")
        fits_[label], results[label] = last_search_files(path)
    if not fits_:
        fail("--fit or --smooth: expected at least one fit")
    for label in list(data_for) + list(results):
        if label not in fits_:
            fail(f"--data-for/--result: label {label!r} names no --fit; expected one of {list(fits_)}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = len(fits_)
    fig, axes = plt.subplots(rows, 3, figsize=(10.0, 3.2 * rows), squeeze=False)
    for row, (label, fit_path) in enumerate(fits_.items()):
        data_path = data_for.get(label, args.data)
        data, data_scale = read_image(data_path, "DATA")
        if data_scale is None:
            fail(f"{data_path}[DATA|PIXSCALE]: missing pixel scale")
        central, _ = read_image(data_path, "CENTRAL", required=False)
        model, _ = read_image(fit_path, "MODEL")
        normalised, _ = read_image(fit_path, "NORMALISED_RESIDUAL")
        mask, _ = read_image(fit_path, "MASK", required=False)
        for name, image in (("MODEL", model), ("NORMALISED_RESIDUAL", normalised), ("MASK", mask)):
            if image is not None and image.shape != data.shape:
                fail(f"{fit_path}[{name}]: image size differs from {data_path}[DATA]; got {image.shape}; "
                     f"expected {data.shape}")
        extent = extent_of(data, data_scale)
        used = mask > 0.5 if mask is not None else np.ones(data.shape, bool)
        vmax = np.nanmax(data[used]) if used.any() else np.nanmax(data)
        vmin = min(0.0, np.nanmin(model))
        panels = (
            ("data", data, dict(cmap="viridis", vmin=vmin, vmax=vmax)),
            ("model", model, dict(cmap="viridis", vmin=vmin, vmax=vmax)),
            ("normalised residual", np.where(used, normalised, np.nan),
             dict(cmap="RdBu_r", vmin=-args.residual_range, vmax=args.residual_range)),
        )
        x = np.linspace(extent[0], extent[1], data.shape[1])
        y = np.linspace(extent[2], extent[3], data.shape[0])
        for col, (title, image, style) in enumerate(panels):
            ax = axes[row][col]
            ax.set_facecolor("0.85")  # masked pixels
            shown = ax.imshow(image, origin="lower", extent=extent, interpolation="nearest", **style)
            if central is not None and central.shape == data.shape and central.max() > 0:
                ax.contour(x, y, central, levels=[0.5], colors="cyan", linewidths=1.0)
            if args.half_width:
                ax.set_xlim(-args.half_width, args.half_width)
                ax.set_ylim(-args.half_width, args.half_width)
            heading = f"{label}: {title}"
            if col == 2 and label in results:
                heading += f"  ($\\chi^2$/pix = {chi2_of(results[label]):.3f})"
            ax.set_title(heading, fontsize=9)
            ax.set_xlabel("x [arcsec]", fontsize=8)
            ax.set_ylabel("y [arcsec]", fontsize=8)
            unit = r"$\sigma$" if col == 2 else "e$^-$/pix/s"
            fig.colorbar(shown, ax=ax, fraction=0.046, label=unit)
    if any(read_image(data_for.get(l, args.data), "CENTRAL", required=False)[0] is not None for l in fits_):
        fig.text(0.01, 0.005, "cyan outline: central-image region (noise inflated); grey: masked pixels",
                 fontsize=7)
    fig.tight_layout()
    fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
