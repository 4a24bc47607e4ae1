#!/usr/bin/env python3
"""Fig. 2 of He et al. 2022: iso-density contours of a convergence map (black) against its
multi-Gaussian expansion (red), evenly log-spaced (0.4 dex apart), on an inner panel (the
finest map) and an outer panel (the widest map) to show the MGE holds to large radius.

    fig2_mge_contours.py --map fine.fits --map coarse.fits --hdu KAPPA_STARS --mge mge.json -o fig2.png

The MGE is read from the model JSON that mge-fit writes; its Gaussians are evaluated with
the suite's definition kappa0 exp(-(q x'^2 + y'^2/q) / (2 sigma^2)), x' along phi.
Pixel centres follow the map's linear WCS (CRVAL + (i + 1 - CRPIX) CDELT, arcsec).
"""
import argparse
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from astropy.io import fits
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs


def read_map(path, hdu):
    with fits.open(path) as h:
        if hdu not in h:
            sys.exit(f"fig2_mge_contours: {path}[{hdu}]: no such extension")
        data = np.asarray(h[hdu].data, dtype=float)
        head = h[hdu].header
    scale = head.get("CDELT1", head.get("PIXSCALE"))
    ny, nx = data.shape
    x = head.get("CRVAL1", 0.0) + (np.arange(nx) + 1 - head.get("CRPIX1", 0.5 * (nx + 1))) * scale
    y = head.get("CRVAL2", 0.0) + (np.arange(ny) + 1 - head.get("CRPIX2", 0.5 * (ny + 1))) * scale
    return x, y, data, scale


def mge_kappa(model, x, y):
    entry = next(m for m in model["mass"] if m["type"] == "mge")
    cx, cy = entry.get("centre", [0.0, 0.0])
    xx, yy = np.meshgrid(x - cx, y - cy)
    kappa = np.zeros_like(xx)
    for g in entry["gaussians"]:
        phi = np.radians(g["phi"])
        xp = np.cos(phi) * xx + np.sin(phi) * yy
        yp = -np.sin(phi) * xx + np.cos(phi) * yy
        kappa += g["kappa0"] * np.exp(-(g["q"] * xp**2 + yp**2 / g["q"]) / (2 * g["sigma"] ** 2))
    return kappa


def panel(ax, x, y, data, model, half_width, step_dex, title):
    inside = (np.abs(x) <= half_width)[None, :] & (np.abs(y) <= half_width)[:, None]
    values = data[inside & (data > 0)]
    top = np.log10(values.max())
    bottom = np.log10(np.percentile(values, 1))
    levels = 10 ** np.arange(top - step_dex / 2, bottom, -step_dex)[::-1]
    ax.contour(x, y, data, levels=levels, colors="black", linewidths=0.8)
    ax.contour(x, y, model, levels=levels, colors="red", linewidths=0.8, linestyles="--")
    ax.set_xlim(-half_width, half_width)
    ax.set_ylim(-half_width, half_width)
    ax.set_aspect("equal")
    ax.set_xlabel("x [arcsec]")
    ax.set_ylabel("y [arcsec]")
    ax.set_title(title, fontsize=9)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--map", action="append", required=True, help="FITS map (finest first or any order)")
    parser.add_argument("--hdu", default="KAPPA_STARS")
    parser.add_argument("--mge", required=True, help="model JSON from mge-fit")
    parser.add_argument("--report", help="mge-fit --report JSON (relative errors for the title)")
    parser.add_argument("--label", default="", help="text added to the title (e.g. 'test map')")
    parser.add_argument("--step-dex", type=float, default=0.4, help="contour spacing in dex (paper: 0.4)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    maps = sorted((read_map(p, args.hdu) for p in args.map), key=lambda m: m[3])
    with open(args.mge) as f:
        model = json.load(f)
    fit = {}
    if args.report:
        with open(args.report) as f:
            fit = json.load(f).get("fit", {})
    err = fit.get("relative_error", {}).get("cells", {})
    n_gauss = len(next(m for m in model["mass"] if m["type"] == "mge")["gaussians"])
    fig, axes = plt.subplots(1, 2 if len(maps) > 1 else 1, figsize=(9 if len(maps) > 1 else 4.8, 4.4))
    axes = np.atleast_1d(axes)
    chosen = [maps[0]] + ([maps[-1]] if len(maps) > 1 else [])
    for ax, (x, y, data, scale) in zip(axes, chosen):
        half = min(np.abs(x).max(), np.abs(y).max())
        panel(ax, x, y, data, mge_kappa(model, x, y), half, args.step_dex,
              f"{args.hdu}, {scale:g}\" pixels: map (black) vs MGE (red)")
    suptitle = f"{n_gauss} Gaussians"
    if err:
        suptitle += f"; relative error max {100 * err['max']:.2g}%, median {100 * err['median']:.2g}%"
    if args.label:
        suptitle = f"{args.label}: {suptitle}"
    fig.suptitle(suptitle, fontsize=10)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
