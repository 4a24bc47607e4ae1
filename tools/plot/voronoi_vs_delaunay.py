#!/usr/bin/env python3
"""Voronoi (nearest-cell) vs Delaunay (barycentric) source mapping: ln Z along a 1-D scan of the Einstein radius.

He et al. 2022 attribute their "patchy" posteriors to the nearest-cell (Voronoi) mapping of the paper's software:
a small change of the mass moves sub-pixels across cell boundaries, so ln Z jumps; barycentric (Delaunay) weights
change continuously. The input is the JSON of bench/pixelised_scan.cpp (`bin/bench-pixelised_scan OUT.json`):
for each scan ("fine", "wide") the Einstein radii, ln Z per mapping and the roughness (RMS second difference,
lib/inversion/scan.hpp). One panel per scan; ln Z is drawn relative to the Delaunay maximum of that scan, and the
legend gives each mapping's roughness (and its median, when the JSON has it).

Usage: voronoi_vs_delaunay.py --scan results/bench/pixelised_scan.json -o voronoi_vs_delaunay.png
"""
import argparse
import json
import sys

import numpy as np
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs

MAPPINGS = (("nearest_cell", "Voronoi (nearest cell)", "tab:red"), ("delaunay", "Delaunay (barycentric)", "tab:blue"))


def fail(message):
    sys.exit(f"voronoi_vs_delaunay: {message}")


def need(node, path, key_path):
    value = node
    for key in key_path.split("."):
        if not isinstance(value, dict) or key not in value:
            fail(f"{path}[{key_path}]: missing key")
        value = value[key]
    return value


def numbers(node, path, key_path):
    value = need(node, path, key_path)
    if not isinstance(value, list) or not value or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        fail(f"{path}[{key_path}]: expected a non-empty list of numbers")
    return np.asarray(value, dtype=float)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scan", required=True, help="bench-pixelised_scan JSON output")
    parser.add_argument("-o", "--output", required=True, help="PNG to write")
    args = parser.parse_args()
    if not args.output.endswith(".png"):
        fail(f"{args.output}: expected a .png output")
    try:
        with open(args.scan) as f:
            document = json.load(f)
    except (OSError, ValueError) as error:
        fail(f"{args.scan}: cannot read JSON ({error})")
    scans = need(document, args.scan, "scans")
    if not isinstance(scans, dict) or not scans:
        fail(f"{args.scan}[scans]: expected an object of scans")
    truth = need(document, args.scan, "dataset.true_einstein_radius")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(scans), figsize=(5.5 * len(scans), 4.2), squeeze=False)
    for ax, name in zip(axes[0], scans):
        x = numbers(document, args.scan, f"scans.{name}.einstein_radius")
        reference = None
        curves = []
        for key, label, colour in MAPPINGS:
            y = numbers(document, args.scan, f"scans.{name}.{key}.log_evidence")
            if y.size != x.size:
                fail(f"{args.scan}[scans.{name}.{key}.log_evidence]: {y.size} values for {x.size} radii")
            roughness = need(document, args.scan, f"scans.{name}.{key}.roughness")
            median = document["scans"][name][key].get("median_roughness")  # older scans lack it
            curves.append((y, label, colour, (roughness, median)))
            if key == "delaunay":
                finite = y[np.isfinite(y)]
                reference = finite.max() if finite.size else 0.0
        for y, label, colour, (roughness, median) in curves:
            text = f"{label}: roughness {roughness:.3g} nats" + (f" (median {median:.3g})" if median is not None else "")
            ax.plot(x, y - reference, ".-", ms=3, lw=0.8, color=colour, label=text)
        ax.axvline(truth, color="0.5", ls=":", lw=1, label="true $\\theta_E$")
        step = need(document, args.scan, f"scans.{name}.step")
        ax.set_title(f"{name} scan, step {step:.1e}\"")
        ax.set_xlabel("Einstein radius [arcsec]")
        ax.set_ylabel("ln Z - max ln Z (Delaunay)")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
