#!/usr/bin/env python3
"""Fig. 9 of He et al. 2022: the stellar map ("lens light"), the best-fit cored Sersics and
the normalised residuals, one row per fit (e.g. projection 1 and 2, or two versus three
components).

    fig9_light_fits.py --fit p1-residuals.fits --name "Projection 1" [--fit ... --name ...] -o fig9.png

Each --fit is the FITS file `fit-light --residuals` writes (DATA, MODEL, NORMALISED_RESIDUAL;
RELNOISE = the relative noise used to normalise). The first two columns share a log scale.
"""
import argparse

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from astropy.io import fits
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--fit", action="append", required=True, help="residual FITS from fit-light")
    parser.add_argument("--name", action="append", default=[], help="row label, one per --fit")
    parser.add_argument("--label", default="", help="figure title (e.g. 'test map')")
    parser.add_argument("--limit", type=float, default=3.0, help="colour range of the normalised residuals")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    rows = len(args.fit)
    fig, axes = plt.subplots(rows, 3, figsize=(10, 3.2 * rows), squeeze=False)
    for row, path in enumerate(args.fit):
        with fits.open(path) as h:
            data, model = h["DATA"].data.astype(float), h["MODEL"].data.astype(float)
            resid = h["NORMALISED_RESIDUAL"].data.astype(float)
            head = h["DATA"].header
            relnoise = h["NORMALISED_RESIDUAL"].header.get("RELNOISE", float("nan"))
        scale = head.get("CDELT1", head.get("PIXSCALE", 1.0))
        ny, nx = data.shape
        half_x, half_y = 0.5 * nx * scale, 0.5 * ny * scale
        extent = [-half_x, half_x, -half_y, half_y]
        positive = data[data > 0]
        vmin, vmax = np.log10(np.percentile(positive, 1)), np.log10(positive.max())
        name = args.name[row] if row < len(args.name) else path
        fitted = resid != 0
        rms = np.sqrt(np.mean(resid[fitted] ** 2)) if fitted.any() else float("nan")
        for col, (image, title, kwargs) in enumerate([
                (np.log10(np.where(data > 0, data, np.nan)), f"{name}: map (log10)", dict(vmin=vmin, vmax=vmax)),
                (np.log10(np.where(model > 0, model, np.nan)), "cored Sersic model (log10)", dict(vmin=vmin, vmax=vmax)),
                (resid, f"normalised residual (noise {100 * relnoise:g}%), rms {rms:.2f}",
                 dict(vmin=-args.limit, vmax=args.limit, cmap="RdBu_r"))]):
            ax = axes[row, col]
            im = ax.imshow(image, origin="lower", extent=extent, **kwargs)
            ax.set_title(title, fontsize=9)
            ax.set_xlabel("x [arcsec]")
            ax.set_ylabel("y [arcsec]")
            fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    if args.label:
        fig.suptitle(args.label, fontsize=10)
    fig.tight_layout()
    fig.savefig(args.output, dpi=90, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
