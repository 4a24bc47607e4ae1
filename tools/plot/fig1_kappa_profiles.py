#!/usr/bin/env python3
"""Fig. 1 of He et al. 2022: azimuthally averaged convergence of stars, dark matter and total.

Usage: fig1_kappa_profiles.py --map p1=kappa_p1.fits --map p2=kappa_p2.fits
           [--analytic p1=exact_p1.fits ...] -o paper/fig1_kappa_profiles.png
Each FITS is a bin/kappa-map output (KAPPA_STARS, KAPPA_DARK, KAPPA_TOTAL; CDELT1 in arcsec).
Particle maps are drawn as lines, exact projections (--analytic) as thin black dotted lines.
Colours as the paper: stars yellow, dark matter blue, total red.
"""
import argparse

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from astropy.io import fits
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs

COLOURS = {"KAPPA_STARS": "#e6b800", "KAPPA_DARK": "#1f5fbf", "KAPPA_TOTAL": "#d62728"}
LABELS = {"KAPPA_STARS": "stars", "KAPPA_DARK": "dark matter", "KAPPA_TOTAL": "total"}
STYLES = ["-", "--", ":", "-."]


def profile(path, extension, edges):
    with fits.open(path) as f:
        image = f[extension].data.astype(float)
        scale = f[extension].header["CDELT1"]
    ny, nx = image.shape
    x = (np.arange(nx) - (nx - 1) / 2) * scale
    y = (np.arange(ny) - (ny - 1) / 2) * scale
    r = np.hypot(*np.meshgrid(x, y))
    total, _ = np.histogram(r, edges, weights=image)
    count, _ = np.histogram(r, edges)
    with np.errstate(invalid="ignore", divide="ignore"):
        return total / count


def parse(pairs):
    out = []
    for item in pairs or []:
        name, _, path = item.partition("=")
        if not path:
            raise SystemExit(f"fig1: expected name=file.fits, got {item!r}")
        out.append((name, path))
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--map", action="append", required=True, help="name=kappa.fits (particles)")
    parser.add_argument("--analytic", action="append", help="name=kappa.fits (exact projection)")
    parser.add_argument("--rmin", type=float, default=0.02)
    parser.add_argument("--rmax", type=float, default=5.0)
    parser.add_argument("--kpc-per-arcsec", type=float, default=3.405)
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    edges = np.geomspace(args.rmin, args.rmax, 40)
    centres = np.sqrt(edges[1:] * edges[:-1])
    fig, ax = plt.subplots(figsize=(5.2, 4.2))
    for i, (name, path) in enumerate(parse(args.map)):
        for ext in ("KAPPA_STARS", "KAPPA_DARK", "KAPPA_TOTAL"):
            ax.plot(centres, profile(path, ext, edges), STYLES[i % 4], color=COLOURS[ext],
                    label=f"{LABELS[ext]} ({name})")
    for name, path in parse(args.analytic):
        for ext in ("KAPPA_STARS", "KAPPA_DARK", "KAPPA_TOTAL"):
            ax.plot(centres, profile(path, ext, edges), ":", color="k", lw=0.8)
    ax.axhline(1.0, color="0.6", lw=0.6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("R [arcsec]")
    ax.set_ylabel(r"$\kappa$ (azimuthal mean), $z_l=0.2$, $z_s=2.5$")
    top = ax.secondary_xaxis("top", functions=(lambda a: a * args.kpc_per_arcsec, lambda k: k / args.kpc_per_arcsec))
    top.set_xlabel("R [kpc]")
    ax.legend(fontsize=7, ncol=2, frameon=False)
    fig.tight_layout()
    fig.savefig(args.output, dpi=110, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
