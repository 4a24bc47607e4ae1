#!/usr/bin/env python3
"""A figure that states why a refine posterior (paper Figs 7/8) does not exist.

refine --only-if-above 5 skips the refinement when the grid's maximum Delta lnL is not above
the paper's threshold (§3.2.4) and records that in refine.json; the DAG's per-fit corner
figure is then this note, so that every fit has the same figure files and the report can say
what happened.

    note_figure.py --refine refine.json -o fig7.png
"""
import argparse
import json
import os
import re
import sys
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
import provenance  # noqa: E402  (tools/plot/provenance.py)


def fail(message):
    print(f"note_figure: {message}", file=sys.stderr)
    sys.exit(1)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--refine", required=True, help="refine.json (sublens/refine v1) with skipped = true")
    parser.add_argument("-o", "--output", required=True, help="PNG to write")
    args = parser.parse_args()
    try:
        with open(args.refine) as handle:
            refine = json.load(handle)
    except (OSError, ValueError) as error:
        fail(f"{args.refine}: {error}")
    if refine.get("schema") != "sublens/refine":
        fail(f"{args.refine}[schema]: expected 'sublens/refine', got {refine.get('schema')!r}")
    if not refine.get("skipped"):
        fail(f"{args.refine}[skipped]: expected true (this refine ran; plot its samples instead)")
    lines = ["refine skipped"]
    for key in ("reason", "max_delta_log_likelihood", "threshold"):
        if key in refine:
            value = refine[key]
            if isinstance(value, str):
                # refine.json keeps exact numbers ("-0.13092908834369155"); the note shows 2 decimals.
                value = re.sub(r"-?\d+\.\d{3,}(?:e[-+]?\d+)?", lambda m: f"{float(m.group()):.2f}", value)
            lines.append(f"{key}: {value:.2f}" if isinstance(value, float) else f"{key}: {value}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figure = plt.figure(figsize=(5, 2.2))
    figure.text(0.5, 0.5, "\n".join(lines), ha="center", va="center", wrap=True, fontsize=10)
    figure.savefig(args.output, dpi=80, format="png", metadata=provenance.png_metadata())
    if not os.path.exists(args.output):
        fail(f"{args.output}: not written")


if __name__ == "__main__":
    main()
