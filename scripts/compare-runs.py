#!/usr/bin/env python3
"""Two reproductions side by side, fit by fit (issue 9: how far a rerun moves the science).

For every <projection>/<dataset>/<fit> that both results folders hold: the smooth fit's max
ln L, the grid's max Delta L with its cell and verdict, the best cell's subhalo mass, and the
refine's Delta L and log10 m200 median with its 99% interval (or "skipped"). Then how many
verdicts agree (and how far the smooth fits' max ln L are apart). Reads only smooth.json, grid.json and refine.json, so a folder of JSONs from
git (no FITS) will do, and a fit one folder lacks is listed as missing there.

usage: compare-runs.py LABEL_A RESULTS_A LABEL_B RESULTS_B [-o OUT.md]
"""
import argparse
import json
import os
import statistics
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools", "plot"))
import provenance  # noqa: E402  (tools/plot/provenance.py)


def fail(message):
    print(f"compare-runs: {message}", file=sys.stderr)
    sys.exit(1)


def load(path):
    if not os.path.exists(path):
        return None
    try:
        with open(path) as handle:
            return json.load(handle)
    except ValueError as error:
        fail(f"{path}: not JSON ({error})")


def fits_of(results):
    found = set()
    for projection in sorted(os.listdir(results)):
        top = os.path.join(results, projection)
        if not (projection.startswith("p") and os.path.isdir(top)):
            continue
        for dataset in sorted(os.listdir(top)):
            folder = os.path.join(top, dataset)
            if not os.path.isdir(folder):
                continue
            for fit in sorted(os.listdir(folder)):
                if any(os.path.exists(os.path.join(folder, fit, name)) for name in ("smooth.json", "grid.json")):
                    found.add((projection, dataset, fit))
    return found


def summary(results, key):
    folder = os.path.join(results, *key)
    smooth, grid, refine = (load(os.path.join(folder, name)) for name in ("smooth.json", "grid.json", "refine.json"))
    if grid is None:
        # A run in progress: the smooth fit is done, its grid not yet.
        return None if smooth is None else {"smooth": smooth.get("max_log_likelihood"), "dl": None, "verdict": None}
    where = os.path.join(folder, "grid.json")
    try:
        best = grid["max"]
        row = {"smooth": smooth.get("max_log_likelihood") if smooth else None,
               "dl": best["delta_log_likelihood"], "cell": best["cell"], "verdict": best["verdict"],
               "mass": best.get("best", {}).get("log10_m200")}
    except (KeyError, TypeError):
        fail(f"{where}[max]: missing delta_log_likelihood, cell or verdict")
    if refine is None:
        row["refine"] = "missing"
    elif refine.get("skipped"):
        row["refine"] = "skipped"
    else:
        mass = refine.get("posterior", {}).get(f"{refine.get('subhalo_name', 'subhalo')}.log10_m200", {})
        interval = mass.get("interval_99") or [None, None]
        row["refine"] = (f"{refine.get('delta_log_likelihood', float('nan')):.1f}; "
                         f"{mass.get('median', float('nan')):.2f} [{interval[0]:.2f}, {interval[1]:.2f}]"
                         if mass else f"{refine.get('delta_log_likelihood', float('nan')):.1f}")
    return row


def cell_text(row):
    if row is None:
        return "missing", "", ""
    if row["dl"] is None:
        return "no grid yet", "", ""
    mass = "" if row["mass"] is None else f"{row['mass']:.2f}"
    return f"{row['dl']:.1f} ({row['cell']}, {row['verdict']})", mass, row["refine"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("label_a")
    parser.add_argument("results_a")
    parser.add_argument("label_b")
    parser.add_argument("results_b")
    parser.add_argument("-o", "--output", default="-", help="Markdown file (- = stdout)")
    args = parser.parse_args()
    for folder in (args.results_a, args.results_b):
        if not os.path.isdir(folder):
            fail(f"{folder}: not a folder")
    keys = sorted(fits_of(args.results_a) | fits_of(args.results_b))
    if not keys:
        fail(f"{args.results_a}, {args.results_b}: no <projection>/<dataset>/<fit>/smooth.json or grid.json in either")
    a_name, b_name = args.label_a, args.label_b
    lines = [f"| fit | smooth max ln L, {a_name} / {b_name} | max ΔL (cell, verdict), {a_name} | {b_name} | "
             f"best cell log10 m, {a_name} | {b_name} | refine ΔL; log10 m [99%], {a_name} | {b_name} |",
             "| --- | --- | --- | --- | ---: | ---: | --- | --- |"]
    same = both = smooth_both = 0
    smooth_gaps = []
    for key in keys:
        a, b = summary(args.results_a, key), summary(args.results_b, key)
        smooth = " / ".join("-" if r is None or r["smooth"] is None else f"{r['smooth']:.1f}" for r in (a, b))
        (dl_a, m_a, r_a), (dl_b, m_b, r_b) = cell_text(a), cell_text(b)
        lines.append(f"| {'/'.join(key)} | {smooth} | {dl_a} | {dl_b} | {m_a} | {m_b} | {r_a} | {r_b} |")
        if a is not None and b is not None and a["smooth"] is not None and b["smooth"] is not None:
            smooth_both += 1
            smooth_gaps.append(abs(a["smooth"] - b["smooth"]))
        if a is not None and b is not None and a["verdict"] is not None and b["verdict"] is not None:
            both += 1
            same += a["verdict"] == b["verdict"]
    smooth_note = (f" The smooth fits' max ln L differ by {min(smooth_gaps):.1f} to {max(smooth_gaps):.1f} "
                   f"(median {statistics.median(smooth_gaps):.1f}) over the {smooth_both} in both."
                   if smooth_gaps else "")
    lines += ["", f"{both} fits with a grid in both; the verdicts agree on {same} of them.{smooth_note}", "",
              f"Made by `scripts/compare-runs.py` at commit `{provenance.git_commit(HERE)}`: `{provenance.command_line()}`"]
    text = "\n".join(lines) + "\n"
    if args.output == "-":
        sys.stdout.write(text)
    else:
        temporary = args.output + ".tmp"
        with open(temporary, "w") as handle:
            handle.write(text)
        os.replace(temporary, args.output)


if __name__ == "__main__":
    main()
