#!/usr/bin/env python3
"""Fig. 4 of He et al. 2022: the fitting flow chart, drawn from the pipeline files.

Usage: fig4_flowchart.py PIPELINE.json [PIPELINE.json ...] -o fig4.png

Each pipeline is a column; each search a box naming its model (mass profiles, source),
its live points and where its priors come from. Nothing is typed by hand: change a pipeline
file and the figure follows.
"""
import argparse
import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402
import provenance  # tools/plot/provenance.py: the figure's tool, commit, command line and inputs


def describe_model(model):
    mass = model.get("mass", [])
    names = []
    for entry in mass:
        kind = entry.get("type", "?")
        names.append({"sie": "SIE", "broken_power_law": "eBPL", "power_law": "PL", "shear": "shear",
                      "nfw": "NFW", "stellar": "stars (3 cored Sersic, free M/L)",
                      "nfw_m200": "NFW subhalo"}.get(kind, kind))
    source = model.get("source", {})
    if isinstance(source, list):
        source = source[0] if source else {}
    src = {"sersic": "Sersic", "cored_sersic": "cored Sersic", "pixelised": "pixelised"}.get(
        source.get("type", ""), source.get("type", "none"))
    return " + ".join(names), src


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("pipelines", nargs="+")
    parser.add_argument("-o", "--output", required=True)
    args = parser.parse_args()
    pipelines = []
    for path in args.pipelines:
        with open(path) as handle:
            document = json.load(handle)
        if document.get("schema") != "sublens/pipeline":
            raise SystemExit(f"fig4_flowchart: {path}[schema]: not a sublens/pipeline file")
        pipelines.append((path, document))
    depth = max(len(p["searches"]) for _, p in pipelines)
    fig, ax = plt.subplots(figsize=(4.2 * len(pipelines), 1.6 * depth + 0.8))
    ax.set_xlim(0, len(pipelines))
    ax.set_ylim(-depth - 0.2, 0.6)
    ax.axis("off")
    for column, (path, pipeline) in enumerate(pipelines):
        title = path.rsplit("/", 1)[-1].replace(".json", "")
        ax.text(column + 0.5, 0.35, title, ha="center", va="center", fontsize=10, weight="bold")
        for row, search in enumerate(pipeline["searches"]):
            mass, source = describe_model(search["model"])
            sampler = search.get("sampler", {})
            if sampler.get("search") == "optimise":
                effort = f"maximised: {sampler.get('polish_method', 'nelder_mead')}, {sampler.get('polish_calls')} calls"
            else:
                effort = f"{sampler.get('live_points', 50)} live points"
            lines = [search["name"], f"mass: {mass}", f"source: {source}", effort]
            if search.get("priors_from"):
                lines.append(f"priors from {search['priors_from']}")
            y = -row - 0.5
            box = FancyBboxPatch((column + 0.05, y - 0.4), 0.9, 0.8, boxstyle="round,pad=0.02",
                                 facecolor="#e8eef7", edgecolor="#33507a")
            ax.add_patch(box)
            ax.text(column + 0.5, y, "\n".join(lines), ha="center", va="center", fontsize=7)
            if row > 0:
                ax.annotate("", xy=(column + 0.5, y + 0.42), xytext=(column + 0.5, y + 0.58),
                            arrowprops=dict(arrowstyle="->", color="#33507a"))
    fig.tight_layout()
    fig.savefig(args.output, dpi=110, metadata=provenance.png_metadata())


if __name__ == "__main__":
    main()
