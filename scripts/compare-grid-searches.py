#!/usr/bin/env python3
"""Cell-by-cell comparison of two grid searches of the same smooth fit (e.g. the paper's nested
cells against --cell-search optimise): each cell's max ln L, Delta L against each grid's own
baseline, and calls. Reads DIR/baseline.json and DIR/cells/<k>.json (grid.json not needed, so
an unfinished grid compares on the cells it has). Markdown on stdout.

usage: compare-grid-searches.py LABEL_A DIR_A LABEL_B DIR_B [--cells N]
"""
import json
import math
import os
import sys


def load(path):
    with open(path) as handle:
        return json.load(handle)


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    label_a, dir_a, label_b, dir_b = argv[1:5]
    cells = int(argv[argv.index("--cells") + 1]) if "--cells" in argv else 25
    base_a = load(os.path.join(dir_a, "baseline.json"))
    base_b = load(os.path.join(dir_b, "baseline.json"))
    # A grid's baseline after collect's repolish, when grid.json is there.
    def baseline_logl(directory, baseline):
        grid = os.path.join(directory, "grid.json")
        return load(grid)["baseline"]["max_log_likelihood"] if os.path.exists(grid) else baseline["max_log_likelihood"]
    la, lb = baseline_logl(dir_a, base_a), baseline_logl(dir_b, base_b)
    print(f"| | {label_a} max ln L | {label_b} max ln L | {label_b} − {label_a} | Delta L {label_a} | Delta L {label_b} | calls {label_a} | calls {label_b} | log10 m200 {label_a} | log10 m200 {label_b} |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    print(f"| baseline | {la:.2f} | {lb:.2f} | {lb - la:+.2f} | | | {base_a.get('calls', 0):,} | {base_b.get('calls', 0):,} | | |")
    total_a = total_b = 0
    rows = []
    for k in range(cells):
        pa, pb = (os.path.join(d, "cells", f"{k}.json") for d in (dir_a, dir_b))
        if not (os.path.exists(pa) and os.path.exists(pb)):
            continue
        a, b = load(pa), load(pb)
        ma, mb = a["max_log_likelihood"], b["max_log_likelihood"]
        def mass(result):
            ml = result["max_likelihood"]
            if isinstance(ml, list):
                ml = dict(zip(result["parameters"], ml))
            return math.log10(ml["subhalo.m200"])
        total_a += a.get("calls", 0)
        total_b += b.get("calls", 0)
        rows.append((k, mb - ma, ma - la, mb - lb))
        print(f"| {k} | {ma:.2f} | {mb:.2f} | {mb - ma:+.2f} | {ma - la:.1f} | {mb - lb:.1f} | {a.get('calls', 0):,} | {b.get('calls', 0):,} | {mass(a):.2f} | {mass(b):.2f} |")
    if rows:
        best_a = max(rows, key=lambda r: r[2])
        best_b = max(rows, key=lambda r: r[3])
        diffs = sorted(r[1] for r in rows)
        print()
        print(f"{len(rows)} cells: max Delta L {label_a} {best_a[2]:.1f} (cell {best_a[0]}), {label_b} {best_b[3]:.1f} "
              f"(cell {best_b[0]}); cell max ln L {label_b} − {label_a}: median {diffs[len(diffs) // 2]:+.2f}, "
              f"min {diffs[0]:+.2f}, max {diffs[-1]:+.2f}; calls {total_a:,} against {total_b:,} "
              f"({total_a / max(total_b, 1):.1f}x).")


if __name__ == "__main__":
    main(sys.argv)
