#!/usr/bin/env python3
"""How far each parametric-source smooth fit's maximum ln L lies below the truth's, and how much
of that gap the subhalo search closes.

The mocks are made by `simulate` from the galaxy's MGE (stars + dark) and Table 1's cored Sersic
source, and the dataset keeps the noise-free image (HDU NOISELESS). The truth's ln L on a fit's
mask is then -1/2 [chi^2_truth + sum ln 2 pi sigma^2] with chi^2_truth = sum ((data -
noiseless) / sigma)^2, so the gap to a fit's maximum is

    gap = ln L_truth - ln L_fit = (chi^2_fit - chi^2_truth) / 2

(the normalisation cancels on the same mask). A gap far above the noise (a few nats) says the
smooth model family cannot reproduce the lens, and that residual is what a subhalo can absorb:
the grid's max Delta lnL and the refined Delta lnL are printed beside it (paper §4.2 reads a
false positive as exactly this).

Precision: NOISELESS is traced on simulate's 4x4 sub-grid, the fits on 2x2. For the p1 and p2
mocks the 2x2 image differs from the 4x4 one by sum ((diff)/sigma)^2 = 9.2 and 4.2, and the data's
ln L under the two by 0.6 and 1.4 nats: the gap is good to ~2 nats.

A pixelised fit's ln L is a Bayesian evidence (regularisation and log-determinants), not
comparable with the truth's chi^2; its chi^2 is printed only.

Usage: truth_gap.py RESULTS [--run p1/smooth/ebpl-parametric ...] -o OUT.md (also OUT.json)
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np
from astropy.io import fits

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "plot"))
import provenance  # noqa: E402  (tools/plot/provenance.py)


def fail(message):
    print(f"truth_gap: {message}", file=sys.stderr)
    sys.exit(1)


def load_json(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        fail(f"{path}: cannot read {what}: {e}")


def truth_chi_squared(dataset_path, mask_radius):
    try:
        with fits.open(dataset_path) as h:
            data = h["DATA"].data.astype(float)
            noise = h["NOISE"].data.astype(float)
            noiseless = h["NOISELESS"].data.astype(float)
            scale = float(h["DATA"].header["PIXSCALE"])
    except (OSError, KeyError) as e:
        fail(f"{dataset_path}: needs HDUs DATA, NOISE, NOISELESS and DATA's PIXSCALE: {e}")
    ny, nx = data.shape
    # Pixel centres as lib/imaging (io::pixel_offset): offsets from the image centre.
    y, x = np.mgrid[0:ny, 0:nx]
    x = (x - (nx - 1) / 2.0) * scale
    y = (y - (ny - 1) / 2.0) * scale
    mask = x * x + y * y <= mask_radius * mask_radius
    chi = ((data - noiseless) / noise) ** 2
    return float(chi[mask].sum()), int(mask.sum())


def row_for(results, run):
    folder = os.path.join(results, run)
    smooth_path = os.path.join(folder, "smooth.json")
    if not os.path.exists(smooth_path):
        return None
    smooth = load_json(smooth_path, "the smooth fit")
    try:
        fit = smooth["fit"]
        mask_radius = float(smooth["likelihood"]["mask_radius"])
    except KeyError as e:
        fail(f"{smooth_path}: missing field {e}; expected a sublens/result with fit and likelihood")
    projection, dataset, fit_name = run.split("/")[-3:]
    dataset_path = os.path.join(results, projection, dataset, "dataset.fits")
    chi2_truth, pixels = truth_chi_squared(dataset_path, mask_radius)
    if pixels != int(fit["pixels"]):
        fail(f"{dataset_path}: mask of radius {mask_radius} has {pixels} pixels; "
             f"{smooth_path} fitted {fit['pixels']}")
    row = {"run": run, "fit": fit_name, "pixels": pixels,
           "chi_squared_fit": float(fit["chi_squared"]), "chi_squared_truth": chi2_truth}
    row["gap"] = None if "pixelised" in fit_name else 0.5 * (row["chi_squared_fit"] - chi2_truth)
    grid_path = os.path.join(folder, "grid.json")
    if os.path.exists(grid_path):
        grid = load_json(grid_path, "the grid")
        row["grid_max_delta_log_likelihood"] = max(c["delta_log_likelihood"] for c in grid["cells"])
    refine_path = os.path.join(folder, "refine.json")
    if os.path.exists(refine_path):
        refine = load_json(refine_path, "the refine result")
        row["refine_delta_log_likelihood"] = refine.get("delta_log_likelihood")
    return row


def fmt(value, digits=1):
    return "-" if value is None else f"{value:.{digits}f}"


def git_commit():
    return provenance.git_commit(HERE)  # tools/plot/provenance.py, as every figure's and report's


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("results", help="results folder (the DAG's RESULTS)")
    parser.add_argument("--run", action="append", default=[],
                        help="a fit folder under RESULTS (repeatable; default: every <p>/<dataset>/<fit>)")
    parser.add_argument("-o", "--output", required=True, help="Markdown table; the JSON goes beside it")
    args = parser.parse_args()
    runs = args.run
    if not runs:
        for projection in sorted(os.listdir(args.results)):
            p = os.path.join(args.results, projection)
            if not (projection.startswith("p") and os.path.isdir(p)):
                continue
            for dataset in sorted(os.listdir(p)):
                for fit_name in ("ebpl-parametric", "decomposed-parametric", "ebpl-pixelised",
                                 "decomposed-pixelised"):
                    if os.path.exists(os.path.join(p, dataset, fit_name, "smooth.json")):
                        runs.append(f"{projection}/{dataset}/{fit_name}")
    rows = [r for r in (row_for(args.results, run) for run in runs) if r]
    if not rows:
        fail(f"{args.results}: no smooth.json under the runs asked for")
    lines = ["| fit | pixels | chi^2 fit | chi^2 truth | gap ln L_truth - ln L_fit | grid max dL | refine dL |",
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in rows:
        lines.append(f"| {r['run']} | {r['pixels']} | {r['chi_squared_fit']:.1f} | "
                     f"{r['chi_squared_truth']:.1f} | "
                     f"{fmt(r['gap']) if r['gap'] is not None else 'n/a (evidence)'} | "
                     f"{fmt(r.get('grid_max_delta_log_likelihood'))} | "
                     f"{fmt(r.get('refine_delta_log_likelihood'))} |")
    provenance = {"tool": "tools/report/truth_gap.py", "git_commit": git_commit(),
                  "command_line": " ".join(sys.argv)}
    base = os.path.splitext(args.output)[0]
    directory = os.path.dirname(os.path.abspath(args.output))
    if not os.path.isdir(directory):
        fail(f"{args.output}: the output folder {directory} does not exist")
    for path, text in ((args.output, "\n".join(lines) + "\n"),
                       (base + ".json", json.dumps({"rows": rows, "provenance": provenance},
                                                   indent=2) + "\n")):
        with tempfile.NamedTemporaryFile("w", dir=directory, delete=False, suffix=".tmp") as f:
            f.write(text)
        os.replace(f.name, path)


if __name__ == "__main__":
    main()
