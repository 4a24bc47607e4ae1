#!/usr/bin/env python3
"""Fig. 3 of He et al. 2022 (maps part): stellar and dark-matter convergence of both lines of
sight (rows: projections; columns: stars, dark matter), log colour scale with iso-kappa
contours. The mock-image column comes once bin/simulate writes images (--image name=file).

Usage: fig3_maps.py --map p1=kappa_p1.fits --map p2=kappa_p2.fits [--image p1=img.fits]
           [--datasets experiments/datasets.json] [--half-width 3] -o paper/fig3_maps.png

With --datasets, red crosses mark each projection's subhalo position on its mock image, as the
paper's Fig. 3 does.
"""
import argparse
import json

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from astropy.io import fits
from matplotlib.colors import LogNorm
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs


def parse(pairs):
    out = {}
    for item in pairs or []:
        name, _, path = item.partition("=")
        if not path:
            raise SystemExit(f"fig3: expected name=file.fits, got {item!r}")
        out[name] = path
    return out


def load(path, extension):
    with fits.open(path) as f:
        hdu = f[extension] if extension in f else f[1]
        image = hdu.data.astype(float)
        scale = hdu.header.get("CDELT1", hdu.header.get("PIXSCALE", 1.0))
    ny, nx = image.shape
    extent = [-nx / 2 * scale, nx / 2 * scale, -ny / 2 * scale, ny / 2 * scale]
    return image, extent


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--map", action="append", required=True)
    parser.add_argument("--image", action="append")
    parser.add_argument("--datasets", help="simulate's datasets JSON: mark each projection's subhalo_centre")
    parser.add_argument("--half-width", type=float, default=3.0)
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    maps, images = parse(args.map), parse(args.image)
    positions = {}
    if args.datasets:
        try:
            with open(args.datasets) as handle:
                projections = json.load(handle)["projections"]
            positions = {name: entry["subhalo_centre"] for name, entry in projections.items() if "subhalo_centre" in entry}
        except (OSError, ValueError, KeyError, TypeError) as error:
            raise SystemExit(f"fig3: {args.datasets}: expected a datasets JSON with projections.<name>.subhalo_centre ({error})")
    columns = 3 if images else 2
    fig, axes = plt.subplots(len(maps), columns, figsize=(3.3 * columns, 3.0 * len(maps)), squeeze=False)
    for row, (name, path) in enumerate(maps.items()):
        for col, (ext, title) in enumerate((("KAPPA_STARS", "stars"), ("KAPPA_DARK", "dark matter"))):
            image, extent = load(path, ext)
            ax = axes[row][col]
            positive = image[image > 0]
            norm = LogNorm(vmin=max(positive.min(), positive.max() * 1e-2), vmax=positive.max())
            shown = ax.imshow(np.clip(image, norm.vmin, None), origin="lower", extent=extent, norm=norm, cmap="magma")
            levels = np.geomspace(norm.vmin, norm.vmax, 9)[1:-1]
            x = np.linspace(extent[0], extent[1], image.shape[1])
            y = np.linspace(extent[2], extent[3], image.shape[0])
            ax.contour(x, y, image, levels=levels, colors="w", linewidths=0.5)
            ax.set_xlim(-args.half_width, args.half_width)
            ax.set_ylim(-args.half_width, args.half_width)
            ax.set_title(f"{name}: {title}", fontsize=9)
            ax.set_xlabel("x [arcsec]", fontsize=8)
            ax.set_ylabel("y [arcsec]", fontsize=8)
            fig.colorbar(shown, ax=ax, fraction=0.046, label=r"$\kappa$")
        if images:
            ax = axes[row][2]
            if name in images:
                image, extent = load(images[name], "DATA")
                ax.imshow(image, origin="lower", extent=extent, cmap="gray")
                ax.set_xlim(-args.half_width, args.half_width)
                ax.set_ylim(-args.half_width, args.half_width)
                ax.set_title(f"{name}: mock image", fontsize=9)
                if name in positions:
                    ax.plot(*positions[name], "+", color="red", markersize=10, markeredgewidth=1.5)
            else:
                ax.axis("off")
    fig.tight_layout()
    fig.savefig(args.output, dpi=75, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
