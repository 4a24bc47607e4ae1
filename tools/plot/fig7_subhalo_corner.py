#!/usr/bin/env python3
"""Fig. 7 / 8 (and 12, 13, A2, A4) of He et al. 2022: corner plot of the subhalo posterior.

Parameters: subhalo x, y [arcsec] and log10(m200 / Msun), from the weighted nested-sampling samples
(DIR/refine_search.samples.fits, table SAMPLES with WEIGHT and one column per parameter, written by
lib/sampler/result.cpp; columns subhalo.centre_x, subhalo.centre_y, subhalo.m200). Diagonal: weighted
marginal histograms; off-diagonal: the 68% and 99% highest-density credible contours of weighted 2-d
histograms (the level enclosing that posterior mass). Several runs overlay in different colours; true
values (simulate's truth.json mass entry named "subhalo", or --true) are dashed lines.

--refine label=DIR/refine.json takes a refine's samples from its folder, and lists a refine that was
skipped (its grid's max Delta L not above the threshold) as not refined: the paper's Figs 7, 8, 12, 13,
A2 and A4 overlay the refines of one fit's datasets. --truth once gives one truth for every run (black);
repeated, one per run, in the order --samples then --refine, each drawn in its run's colour.

Usage: fig7_subhalo_corner.py --samples m5e9=refine/refine_search.samples.fits [--samples label=... ]
           [--refine label=DIR/refine.json ...] [--truth truth.json ... | --true 0.81,0.12,9.7]
           [--bins 30] [--title "Fig. 7"] -o fig7.png
"""
import argparse
import json
import sys

import numpy as np
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs

PARAMETERS = ("subhalo.centre_x", "subhalo.centre_y", "subhalo.m200")
LABELS = (r"$x$ [arcsec]", r"$y$ [arcsec]", r"$\log_{10} m_{200}/M_\odot$")
CREDIBLE = (0.68, 0.99)  # the paper's contour levels


def fail(message):
    sys.exit(f"fig7_subhalo_corner: {message}")


def read_samples(path):
    from astropy.io import fits
    try:
        with fits.open(path) as f:
            if "SAMPLES" not in f:
                fail(f"{path}[SAMPLES]: missing table; expected one of {[h.name for h in f]}")
            table = f["SAMPLES"].data
            names = list(table.columns.names)
            for key in ("WEIGHT",) + PARAMETERS:
                if key not in names:
                    fail(f"{path}[SAMPLES|{key}]: missing column; got {names}")
            weight = np.asarray(table["WEIGHT"], dtype=float)
            columns = [np.asarray(table[key], dtype=float) for key in PARAMETERS]
    except OSError as error:
        fail(f"{path}: cannot read FITS ({error})")
    if np.any(columns[2] <= 0):
        fail(f"{path}[SAMPLES|subhalo.m200]: non-positive mass; got min {columns[2].min()}; expected > 0")
    columns[2] = np.log10(columns[2])
    good = np.isfinite(weight) & (weight >= 0) & np.all([np.isfinite(c) for c in columns], axis=0)
    if not good.any() or weight[good].sum() <= 0:
        fail(f"{path}[SAMPLES|WEIGHT]: no sample with positive weight; got {weight.size} rows")
    return np.stack([c[good] for c in columns], axis=1), weight[good] / weight[good].sum()


def read_truth(args):
    if args.true:
        try:
            values = [float(v) for v in args.true.split(",")]
        except ValueError:
            values = []
        if len(values) != 3:
            fail(f"--true: expected x,y,log10_m200; got {args.true!r}")
        return values
    if not args.truth:
        return None
    return truth_values(args.truth[0])


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as error:
        fail(f"{path}: cannot read JSON ({error})")


def refine_samples(path):
    """The samples FITS of a refine (refine.json "search.file" beside it), or None when it was skipped."""
    import os
    refine = load_json(path)
    if refine.get("schema") != "sublens/refine":
        fail(f"{path}[schema]: not a refine result; got {refine.get('schema')!r}; expected 'sublens/refine'")
    if refine.get("skipped"):
        return None
    search = refine.get("search")
    name = search.get("file") if isinstance(search, dict) else None
    if not isinstance(name, str) or not name.endswith(".json"):
        fail(f"{path}[search.file]: expected the refine search's JSON file name; got {name!r}")
    return os.path.join(os.path.dirname(path), name[: -len(".json")] + ".samples.fits")


def truth_values(path):
    truth = load_json(path)
    mass = truth.get("model", {}).get("mass") if isinstance(truth.get("model"), dict) else None
    if not isinstance(mass, list):
        fail(f"{path}[model.mass]: missing or not a list")
    for i, entry in enumerate(mass):
        if isinstance(entry, dict) and entry.get("name") == "subhalo":
            centre, m200 = entry.get("centre"), entry.get("m200")
            if not (isinstance(centre, list) and len(centre) == 2):
                fail(f"{path}[model.mass[{i}].centre]: expected [x, y]; got {centre!r}")
            if not isinstance(m200, (int, float)) or m200 <= 0:
                fail(f"{path}[model.mass[{i}].m200]: expected a positive mass; got {m200!r}")
            return [float(centre[0]), float(centre[1]), float(np.log10(m200))]
    return None


def credible_levels(density, masses):
    """Density thresholds whose super-level sets hold the given posterior masses (highest density first)."""
    flat = np.sort(density.ravel())[::-1]
    cumulative = np.cumsum(flat)
    cumulative /= cumulative[-1]
    levels = [flat[min(np.searchsorted(cumulative, m), flat.size - 1)] for m in masses]
    return levels


def smoothed(density, sigma_bins):
    """density convolved with a Gaussian of sigma_bins bins (separable, zero outside the range), so that
    contours of a few thousand weighted samples are not dominated by bin noise."""
    if sigma_bins <= 0:
        return density
    half = int(np.ceil(3 * sigma_bins))
    offsets = np.arange(-half, half + 1)
    kernel = np.exp(-0.5 * (offsets / sigma_bins) ** 2)
    kernel /= kernel.sum()
    out = np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 0, density)
    return np.apply_along_axis(lambda v: np.convolve(v, kernel, mode="same"), 1, out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--samples", action="append", default=[], help="[label=]samples.fits; repeat to overlay")
    parser.add_argument("--refine", action="append", default=[],
                        help="label=DIR/refine.json: that refine's samples, or 'not refined' when it was skipped")
    parser.add_argument("--truth", action="append",
                        help="simulate's truth.json (mass entry named 'subhalo'); once, or once per run")
    parser.add_argument("--title", help="a title over the whole figure")
    parser.add_argument("--true", help="x,y,log10_m200 of the true subhalo (instead of --truth)")
    parser.add_argument("--bins", type=int, default=30, help="histogram bins per axis")
    parser.add_argument("--smooth", type=float, default=1.0,
                        help="Gaussian smoothing of the 2-d histograms, in bins (0: none)")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    if args.smooth < 0:
        fail(f"--smooth: must be >= 0; got {args.smooth}")
    if args.bins < 3:
        fail(f"--bins: too few; got {args.bins}; expected >= 3")

    if not args.samples and not args.refine:
        fail("--samples or --refine: expected at least one run")
    entries = []  # (label, samples path or None when the refine was skipped)
    for item in args.samples:
        label, sep, path = item.partition("=")
        if not sep:
            label, path = item.rsplit("/", 1)[-1], item
        entries.append((label, path))
    for item in args.refine:
        label, sep, path = item.partition("=")
        if not sep:
            fail(f"--refine: expected label=refine.json; got {item!r}")
        entries.append((label, refine_samples(path)))
    if len({label for label, _ in entries}) != len(entries):
        fail(f"--samples/--refine: a label is given twice; got {[label for label, _ in entries]}")
    if args.truth and args.true:
        fail("--truth and --true: expected one of them")
    if args.truth and len(args.truth) not in (1, len(entries)):
        fail(f"--truth: given {len(args.truth)} times; expected once or once per run ({len(entries)})")
    per_run_truth = bool(args.truth) and len(args.truth) == len(entries) > 1
    runs, run_truths, not_refined = {}, {}, []
    for k, (label, path) in enumerate(entries):
        if path is None:
            not_refined.append(label)
            continue
        runs[label] = read_samples(path)
        if per_run_truth:
            run_truths[label] = truth_values(args.truth[k])
    truth = None if per_run_truth else read_truth(args)

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if not runs:
        fig, ax = plt.subplots(figsize=(7.0, 2.0))
        ax.axis("off")
        ax.text(0.5, 0.5, "no refine ran (each grid's max $\\Delta \\ln L$ was not above the threshold):\n"
                + ", ".join(not_refined), ha="center", va="center", fontsize=10)
        if args.title:
            fig.suptitle(args.title, fontsize=11)
        fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())
        return

    # Common axis ranges: every run's 0.1-99.9% weighted range, widened to include the truth.
    lows, highs = [], []
    shown_truths = [t for t in [truth] + list(run_truths.values()) if t is not None]
    for points, weight in runs.values():
        for d in range(3):
            order = np.argsort(points[:, d])
            cdf = np.cumsum(weight[order])
            lows.append((d, points[order, d][np.searchsorted(cdf, 0.001)]))
            highs.append((d, points[order, d][min(np.searchsorted(cdf, 0.999), cdf.size - 1)]))
    ranges = []
    for d in range(3):
        lo = min(v for k, v in lows if k == d)
        hi = max(v for k, v in highs if k == d)
        for t in shown_truths:
            lo, hi = min(lo, t[d]), max(hi, t[d])
        # Room for the smoothing kernel (3 sigma) so contours are not cut at the axes.
        fraction = 0.05 + 3.0 * args.smooth / args.bins
        pad = fraction * (hi - lo) if hi > lo else fraction * max(abs(lo), 1.0)
        ranges.append((lo - pad, hi + pad))

    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(3, 3, figsize=(7.0, 7.0))
    for k, (label, (points, weight)) in enumerate(runs.items()):
        colour = colours[k % len(colours)]
        for i in range(3):
            for j in range(3):
                ax = axes[i][j]
                if j > i:
                    ax.axis("off")
                    continue
                if i == j:
                    ax.hist(points[:, i], bins=args.bins, range=ranges[i], weights=weight, histtype="step",
                            color=colour, density=True, label=label)
                    continue
                density, xe, ye = np.histogram2d(points[:, j], points[:, i], bins=args.bins,
                                                 range=[ranges[j], ranges[i]], weights=weight)
                density = smoothed(density, args.smooth)
                levels = sorted(set(credible_levels(density, CREDIBLE)))
                xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
                if len(levels) >= 1 and density.max() > levels[0]:
                    # contour draws the 99% (lower density) dashed-thin and the 68% solid.
                    bounds = levels + [density.max() * 1.0001]
                    ax.contourf(xc, yc, density.T, levels=bounds, colors=[colour], alpha=0.15)
                    ax.contour(xc, yc, density.T, levels=levels, colors=[colour],
                               linewidths=[0.8, 1.5][-len(levels):])
                else:
                    ax.plot(points[:, j], points[:, i], ".", color=colour, markersize=1)
    for i in range(3):
        for j in range(i + 1):
            ax = axes[i][j]
            ax.set_xlim(ranges[j])
            if i != j:
                ax.set_ylim(ranges[i])
            marks = [(truth, "black")] if truth is not None else []
            marks += [(t, colours[list(runs).index(label) % len(colours)]) for label, t in run_truths.items()
                      if t is not None]
            for t, colour in marks:
                ax.axvline(t[j], color=colour, linestyle="--", linewidth=1.0)
                if i != j:
                    ax.axhline(t[i], color=colour, linestyle="--", linewidth=1.0)
                    ax.plot(t[j], t[i], "s", color=colour, markersize=3)
            if i == 2:
                ax.set_xlabel(LABELS[j])
            else:
                ax.set_xticklabels([])
            if j == 0 and i > 0:
                ax.set_ylabel(LABELS[i])
            elif i == j:
                ax.set_yticks([])
            else:
                ax.set_yticklabels([])
    handles, names = axes[0][0].get_legend_handles_labels()
    heading = "contours: 68%, 99%" + ("\ndashed: truth" if shown_truths else "")
    if not_refined:
        heading += "\nnot refined: " + ", ".join(not_refined)
    fig.legend(handles, names, loc="upper right", bbox_to_anchor=(0.97, 0.97), fontsize=8,
               title=heading, title_fontsize=8)
    if args.title:
        fig.text(0.97, 0.70, args.title, ha="right", va="top", fontsize=10)
    fig.subplots_adjust(left=0.12, right=0.97, bottom=0.1, top=0.97, wspace=0.08, hspace=0.08)
    fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
