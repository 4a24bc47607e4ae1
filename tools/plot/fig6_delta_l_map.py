#!/usr/bin/env python3
"""Fig. 6 / 11 / A1 / A3 of He et al. 2022: the Delta log-likelihood map of a subhalo grid search.

Each cell of the grid (grid.json "sublens/grid" v1, lib/pipeline/subhalo_search.cpp) is coloured by
Delta ln L = max ln L(macro model + subhalo in the cell) - max ln L(macro model alone), with the value
written in the cell. The colour bar marks the verdict thresholds of the paper (sec. 3.4): Delta ln L > 10
a detection, 5 < Delta ln L <= 10 a tentative one (lib/pipeline detection_verdict). The best cell is
outlined, the best-fitting subhalo position of every cell dotted, and the true subhalo position (simulate's
truth.json mass entry named "subhalo", or --true-position) drawn as a star when there is one.

Several grids make a panel each, in rows of --columns: the paper's Figs 6, 11, A1 and A3 are one fit's
grids with the projections as rows and the datasets (smooth, 5e8, 5e9) as columns, each row on its own
colour scale (--colour-scale row). --truth once marks every panel; repeated, once per grid in order.

Usage: fig6_delta_l_map.py --grid grid/grid.json [--truth truth.json | --true-position 0.81,0.12]
           [--quantity logl|logz] [--grid label=other/grid.json ...] [--columns 3] [--colour-scale row]
           [--title "Fig. 6"] -o fig6.png
"""
import argparse
import json
import sys

import numpy as np
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs

THRESHOLD_TENTATIVE = 5.0  # He et al. 2022 sec. 3.4: Delta ln L > 5 worth refining
THRESHOLD_DETECTION = 10.0  # Delta ln L > 10 a detection


def fail(message):
    sys.exit(f"fig6_delta_l_map: {message}")


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError) as error:
        fail(f"{path}: cannot read JSON ({error})")


def need(node, path, key_path, prefix=""):
    """node[key_path] (dot-separated); prefix is where node sits in the file, for the message."""
    value = node
    for key in key_path.split("."):
        if not isinstance(value, dict) or key not in value:
            fail(f"{path}[{prefix}{key_path}]: missing key")
        value = value[key]
    return value


def number(node, path, key_path, prefix=""):
    value = need(node, path, key_path, prefix)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fail(f"{path}[{prefix}{key_path}]: not a number; got {value!r}")
    return float(value)


def true_position(args):
    if args.true_position:
        try:
            x, y = (float(v) for v in args.true_position.split(","))
        except ValueError:
            fail(f"--true-position: expected x,y in arcsec; got {args.true_position!r}")
        return x, y
    if not args.truth:
        return None
    return truth_position(args.truth[0])


def truth_position(path):
    truth = load_json(path)
    mass = need(truth, path, "model.mass")
    if not isinstance(mass, list):
        fail(f"{path}[model.mass]: not a list")
    for i, entry in enumerate(mass):
        if isinstance(entry, dict) and entry.get("name") == "subhalo":
            centre = need(entry, path, "centre", f"model.mass[{i}].")
            if not (isinstance(centre, list) and len(centre) == 2):
                fail(f"{path}[model.mass[{i}].centre]: expected [x, y]; got {centre!r}")
            return float(centre[0]), float(centre[1])
    return None  # a smooth dataset: no subhalo to mark


def read_grid(path, quantity):
    grid = load_json(path)
    if grid.get("schema") != "sublens/grid":
        fail(f"{path}[schema]: not a grid-search result; got {grid.get('schema')!r}; expected 'sublens/grid'")
    if grid.get("version") != 1:
        fail(f"{path}[version]: unsupported; got {grid.get('version')!r}; expected 1")
    side = int(number(grid, path, "grid.cells_per_side"))
    half = number(grid, path, "grid.half_extent")
    cells = need(grid, path, "cells")
    if not isinstance(cells, list) or len(cells) != side * side:
        fail(f"{path}[cells]: wrong number of cells; got {len(cells) if isinstance(cells, list) else cells!r}; "
             f"expected {side * side}")
    key = "delta_log_likelihood" if quantity == "logl" else "delta_log_evidence"
    values = np.full((side, side), np.nan)  # [row, column], row 0 = bottom (lowest y)
    best = []
    for i, cell in enumerate(cells):
        where = f"cells[{i}]"
        column = int(number(cell, path, "column", where + "."))
        row = int(number(cell, path, "row", where + "."))
        if not (0 <= column < side and 0 <= row < side):
            fail(f"{path}[{where}.column/row]: outside the grid; got ({column}, {row}); expected 0..{side - 1}")
        value = cell.get(key)
        values[row, column] = float(value) if isinstance(value, (int, float)) else np.nan
        b = cell.get("best")
        if isinstance(b, dict) and isinstance(b.get("x"), (int, float)) and isinstance(b.get("y"), (int, float)):
            best.append((b["x"], b["y"]))
    max_cell = grid.get("max", {})
    return values, half, best, max_cell


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--grid", action="append", required=True, help="[label=]grid.json; repeat for panels")
    parser.add_argument("--truth", action="append",
                        help="simulate's truth.json (mass entry named 'subhalo'); once for all panels or once per grid")
    parser.add_argument("--true-position", help="x,y of the true subhalo in arcsec (instead of --truth)")
    parser.add_argument("--quantity", choices=("logl", "logz"), default="logl",
                        help="Delta ln L (the paper's figures) or Delta ln Z")
    parser.add_argument("--vmax", type=float, default=None, help="upper end of the colour scale")
    parser.add_argument("--columns", type=int, default=None, help="panels per row (default: all in one row)")
    parser.add_argument("--colour-scale", choices=("shared", "row"), default="shared",
                        help="one colour scale for every panel, or one per row (the paper's layout)")
    parser.add_argument("--title", help="a title over the whole figure")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()

    grids = {}
    for item in args.grid:
        label, sep, path = item.partition("=")
        if not sep:
            label, path = "", item
        if label in grids:
            fail(f"--grid: label {label!r} given twice; expected one label per panel")
        grids[label] = path
    if args.truth and args.true_position:
        fail("--truth and --true-position: expected one of them")
    if args.truth and len(args.truth) not in (1, len(grids)):
        fail(f"--truth: given {len(args.truth)} times; expected once or once per grid ({len(grids)})")
    if args.truth and len(args.truth) == len(grids) > 1:
        truths = [truth_position(path) for path in args.truth]
    else:
        truths = [true_position(args)] * len(grids)
    columns = args.columns or len(grids)
    if columns < 1:
        fail(f"--columns: expected >= 1; got {columns}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize
    from matplotlib.patches import Rectangle

    loaded = {label: read_grid(path, args.quantity) for label, path in grids.items()}
    rows = (len(loaded) + columns - 1) // columns

    def scale_of(values_list):
        finite = np.concatenate([v[np.isfinite(v)] for v in values_list])
        vmax = args.vmax or max(THRESHOLD_DETECTION + 2.0, float(finite.max()) if finite.size else 0.0)
        # Symmetric about 0 so that small negative cells (a subhalo that does not help) stay pale.
        vmin = min(-vmax, float(finite.min()) if finite.size else -vmax)
        return vmin, vmax

    panels = list(loaded.items())
    if args.colour_scale == "row":
        scales = [scale_of([v[0] for _, v in panels[r * columns:(r + 1) * columns]]) for r in range(rows)]
    else:
        scales = [scale_of([v[0] for _, v in panels])] * rows
    symbol = r"$\Delta \ln L$" if args.quantity == "logl" else r"$\Delta \ln Z$"

    fig, axes = plt.subplots(rows, columns, figsize=(4.6 * columns, 4.4 * rows), squeeze=False)
    for ax in axes.ravel()[len(panels):]:
        ax.axis("off")
    for index, (label, (values, half, best, max_cell)) in enumerate(panels):
        ax = axes[index // columns][index % columns]
        truth = truths[index]
        vmin, vmax = scales[index // columns]
        norm = Normalize(vmin=vmin, vmax=vmax)
        side = values.shape[0]
        shown = ax.imshow(values, origin="lower", extent=[-half, half, -half, half], cmap="RdBu_r", norm=norm,
                          interpolation="nearest")
        size = 2 * half / side
        for row in range(side):
            for column in range(side):
                v = values[row, column]
                cx, cy = -half + (column + 0.5) * size, -half + (row + 0.5) * size
                text = "n/a" if not np.isfinite(v) else f"{v:.1f}"
                dark = np.isfinite(v) and abs(norm(v) - 0.5) > 0.3
                ax.text(cx, cy, text, ha="center", va="center", fontsize=max(6, 13 - side), fontweight="bold",
                        color="white" if dark else "black")
        if isinstance(max_cell.get("column"), int) and isinstance(max_cell.get("row"), int):
            ax.add_patch(Rectangle((-half + max_cell["column"] * size, -half + max_cell["row"] * size), size, size,
                                   fill=False, edgecolor="gold", linewidth=2.0))
        if best:
            bx, by = zip(*best)
            ax.plot(bx, by, ".", color="0.3", markersize=3, label="best position per cell")
        if truth is not None:
            ax.plot(*truth, marker="*", color="lime", markeredgecolor="black", markersize=14, linestyle="none",
                    label="true subhalo")
        ax.set_xlim(-half, half)
        ax.set_ylim(-half, half)
        ax.set_xticks(np.linspace(-half, half, side + 1))
        ax.set_yticks(np.linspace(-half, half, side + 1))
        ax.grid(color="0.5", linewidth=0.5)
        ax.set_xlabel("x [arcsec]")
        ax.set_ylabel("y [arcsec]")
        verdict = max_cell.get("verdict")
        title = f"{label}: " if label else ""
        title += f"max {symbol} = {np.nanmax(values):.1f}" if np.isfinite(values).any() else "no finite cell"
        if verdict and args.quantity == "logl":
            title += f" ({verdict})"
        ax.set_title(title, fontsize=9)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=7, frameon=False)
        bar = fig.colorbar(shown, ax=ax, fraction=0.046, label=symbol)
        for threshold, style in ((THRESHOLD_TENTATIVE, "--"), (THRESHOLD_DETECTION, "-")):
            if threshold <= vmax:
                bar.ax.axhline(threshold, color="black", linestyle=style, linewidth=1.2)
        # Threshold ticks first; drop any tick closer than 5% of the range to one already kept (legibility).
        ticks = []
        for t in (THRESHOLD_DETECTION, THRESHOLD_TENTATIVE, round(vmin, 1), round(vmax, 1), 0.0):
            if all(abs(t - k) > 0.05 * (vmax - vmin) for k in ticks):
                ticks.append(t)
        bar.set_ticks(sorted(ticks))
        bar.ax.tick_params(labelsize=7)
    fig.text(0.01, 0.01, "colour bar: dashed 5 (tentative), solid 10 (detection); gold: best cell",
             fontsize=7)
    if args.title:
        fig.suptitle(args.title, fontsize=11)
    fig.tight_layout(rect=(0, 0.03 / rows, 1, 1))
    fig.savefig(args.output, dpi=80, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
