#!/usr/bin/env python3
"""Summarise the DAG's step timings (issue 9 item 4) into a markdown table.

Every recipe of experiments/reproduce.mk runs its tool through scripts/timed.sh, which writes
TARGET.time ("wall_s=.. max_rss_kb=.. exit=0 cmd=..."). This script reads every *.time under
RESULTS and writes, per kind of step (tool, and for grid-search baseline / cell / collect),
the count, total and largest wall time and the peak memory, then the sum over all steps
(the serial time: with make -jN the elapsed time is shorter).

    timings.py RESULTS --profile quick -o RESULTS/timings.md
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plot"))
import provenance  # noqa: E402  (tools/plot/provenance.py)


def fail(message):
    print(f"timings: {message}", file=sys.stderr)
    sys.exit(1)


def parse(path):
    with open(path) as handle:
        line = handle.read().strip()
    fields = {}
    head, _, command = line.partition(" cmd=")
    for token in head.split():
        key, _, value = token.partition("=")
        fields[key] = value
    for key in ("wall_s", "max_rss_kb"):
        if key not in fields:
            fail(f"{path}: missing field '{key}' (expected 'wall_s=.. max_rss_kb=.. exit=.. cmd=..')")
    try:
        wall = float(fields["wall_s"])
    except ValueError:
        fail(f"{path}[wall_s]: expected a number, got {fields['wall_s']!r}")
    rss = None if fields["max_rss_kb"] == "NA" else int(fields["max_rss_kb"])
    # CPU seconds (user + system): recorded by GNU time since the step records had them.
    cpu = None
    if "cpu_user_s" in fields and "cpu_sys_s" in fields:
        try:
            cpu = float(fields["cpu_user_s"]) + float(fields["cpu_sys_s"])
        except ValueError:
            fail(f"{path}[cpu_user_s]: expected numbers, got {fields['cpu_user_s']!r}, {fields['cpu_sys_s']!r}")
    # Attempts killed before this one (scripts/timed.sh samples them): the step's whole cost.
    resumed = 0
    if "resumed_attempts" in fields:
        try:
            resumed = int(fields["resumed_attempts"])
            wall += float(fields.get("resumed_wall_s", 0))
            if cpu is not None:
                cpu += float(fields.get("resumed_cpu_s", 0))
        except ValueError:
            fail(f"{path}[resumed_attempts]: expected numbers, got {fields['resumed_attempts']!r}, "
                 f"{fields.get('resumed_cpu_s')!r}, {fields.get('resumed_wall_s')!r}")
    return wall, rss, command, cpu, resumed


def kind_of(command):
    words = command.split()
    tool = words[0] if words else "?"
    if tool.startswith("python"):
        script = next((w for w in words[1:] if w.endswith(".py")), "?")
        return "figure/report: " + os.path.basename(script)
    if tool == "grid-search":
        for flag, name in (("--baseline", "baseline"), ("--cell", "cell"), ("--collect", "collect"),
                           ("--mesh-noise", "mesh noise")):
            if flag in words:
                return f"grid-search {name}"
    return tool


def read_result(output):
    """A step's JSON output, or {} when it is none (unreadable, not JSON, not an object)."""
    try:
        with open(output) as handle:
            result = json.load(handle)
    except (OSError, ValueError):
        return {}
    return result if isinstance(result, dict) else {}


def refine_cost(output, wall, cpu, result=None):
    """A refine rerun on a new grid.json reuses its finished search (refine_search.json) and takes
    a fraction of a second; what the step costs is that search, whose wall time refine.json
    records (its CPU is not recorded: counted as wall). `result`: refine.json already read."""
    result = read_result(output) if result is None else result
    search_wall = result.get("wall_s")
    if isinstance(search_wall, (int, float)) and search_wall > 100 * max(wall, 1e-3):
        return float(search_wall), None
    return wall, cpu


def collect(results, exclude=()):
    steps = []
    excluded = {os.path.normpath(os.path.join(results, name)) for name in exclude}
    for folder, subfolders, files in os.walk(results):
        # Another profile's results inside this one's (the full profile writes to results/,
        # which also holds results/quick/): a folder with its own .settings is not ours, nor
        # one named by --exclude (a fresh clone has no .settings; comparison runs are not steps).
        subfolders[:] = sorted(d for d in subfolders
                               if not os.path.isdir(os.path.join(folder, d, ".settings"))
                               and os.path.normpath(os.path.join(folder, d)) not in excluded)
        for name in sorted(files):
            if name.endswith(".time") and not name.startswith("."):
                path = os.path.join(folder, name)
                wall, rss, command, cpu, resumed = parse(path)
                target = os.path.relpath(path[: -len(".time")], results)
                kind = kind_of(command)
                skipped = False
                if kind == "refine":
                    result = read_result(path[: -len(".time")])
                    wall, cpu = refine_cost(path[: -len(".time")], wall, cpu, result)
                    # A refine whose grid stayed at max Delta L <= 5 writes a skipped result in
                    # no time: no measurement of what a refine costs.
                    skipped = bool(result.get("skipped"))
                step = {"target": target, "kind": kind, "budget_kind": budget_kind(command),
                        "wall_s": wall, "max_rss_kb": rss, "cpu_s": cpu}
                if skipped:
                    step["skipped"] = True
                if resumed:
                    step["resumed_attempts"] = resumed
                steps.append(step)
    return steps


ORDER = ["galaxy", "kappa-map", "mge-fit", "fit-light", "simulate", "fit-smooth", "grid-search baseline",
         "grid-search cell", "grid-search collect", "grid-search mesh noise", "refine", "compare"]


def markdown(steps, profile):
    kinds = {}
    for step in steps:
        kinds.setdefault(step["kind"], []).append(step)
    ordered = [k for k in ORDER if k in kinds] + sorted(k for k in kinds if k not in ORDER)
    total = sum(s["wall_s"] for s in steps)
    peak = max((s["max_rss_kb"] or 0 for s in steps), default=0)
    out = [f"# Step timings, profile `{profile}`", "",
           f"{len(steps)} steps; sum of wall times {total:.1f} s ({total / 60:.1f} min) = the serial time "
           f"(`make -jN` overlaps independent steps); largest peak memory {peak / 1024:.0f} MB.", "",
           "| step | count | total wall [s] | max wall [s] | max wall step | CPU [s] (steps with it) | peak memory [MB] |",
           "| --- | ---: | ---: | ---: | --- | ---: | ---: |"]
    for kind in ordered:
        group = kinds[kind]
        slowest = max(group, key=lambda s: s["wall_s"])
        mem = max((s["max_rss_kb"] or 0 for s in group), default=0)
        timed = [s["cpu_s"] for s in group if s.get("cpu_s") is not None]
        cpu = f"{sum(timed):.1f} ({len(timed)})" if timed else "-"
        out.append(f"| {kind} | {len(group)} | {sum(s['wall_s'] for s in group):.1f} | {slowest['wall_s']:.1f} | "
                   f"`{slowest['target']}` | {cpu} | {mem / 1024:.0f} |")
    resumed = [s for s in steps if s.get("resumed_attempts")]
    if resumed:
        out += ["", f"{len(resumed)} steps were killed and resumed from their checkpoints "
                f"({sum(s['resumed_attempts'] for s in resumed)} killed attempts): their times include the "
                "killed attempts' as sampled by `scripts/timed.sh`, up to one sampling interval short each."]
    out.append("")
    return "\n".join(out)


def median(values):
    """The median of the values that are not None (None when there are none)."""
    values = sorted(v for v in values if v is not None)
    if not values:
        return None
    n = len(values)
    return values[n // 2] if n % 2 else 0.5 * (values[n // 2 - 1] + values[n // 2])


def budget_kind(command):
    """A finer kind for the projection: which fit chain a step belongs to."""
    words = command.split()
    tool = words[0] if words else "?"
    def option(flag):
        return words[words.index(flag) + 1] if flag in words and words.index(flag) + 1 < len(words) else None
    def chain(path_suffix):
        # .../<model>-<source>/<file>: the chain folder of the input (grid-search, refine).
        for word in words[1:]:
            if word.endswith(path_suffix):
                return os.path.basename(os.path.dirname(word))
        return "?"
    if tool == "fit-smooth":
        stop = option("--stop-after")
        if stop == "source_parametric":
            return "first search (per dataset)"
        if stop:
            return "pixelised source stage (per dataset)"
        return f"smooth fit {option('--model')}-{option('--source')}"
    if tool == "grid-search":
        for flag, name in (("--baseline", "baseline"), ("--cell", "cell"), ("--collect", "collect"),
                           ("--mesh-noise", "mesh noise")):
            if flag in words:
                return f"grid {name} {chain('/smooth.json')}"
    if tool == "refine":
        return f"refine {chain('/grid.json')}"
    return kind_of(command)


def projection_markdown(steps, results, projections, datasets, fits, cells):
    """The whole DAG's CPU projected from the measured medians (issue 9 item 7, until make
    reproduce is run whole): every step kind's median CPU (wall where CPU was not recorded)
    times its count in the DAG (a step that reused a finished result counts as measured: its
    time is short, so rerun such steps' results or read the medians with care); refines count only where the grid's max Delta L > 5 (unknown grids: assumed)."""
    groups = {}
    for step in steps:
        # Only the DAG's own steps (not results/comparison/ or other side runs).
        if step["target"].split(os.sep)[0] not in set(projections) | {"galaxy"} or step.get("skipped"):
            continue
        seconds = step["cpu_s"] if step.get("cpu_s") is not None else step["wall_s"]
        groups.setdefault(step["budget_kind"], []).append((seconds, step.get("cpu_s") is None))
    n_sets = len(projections) * len(datasets)
    counts = {"galaxy": 1, "kappa-map": len(projections), "mge-fit": 2 * len(projections),
              "fit-light": len(projections), "simulate": n_sets, "first search (per dataset)": n_sets}
    if any(f.endswith("pixelised") for f in fits):
        counts["pixelised source stage (per dataset)"] = n_sets
    refines = {}
    for fit in fits:
        counts[f"smooth fit {fit}"] = n_sets
        counts[f"grid baseline {fit}"] = n_sets
        counts[f"grid cell {fit}"] = n_sets * cells
        counts[f"grid collect {fit}"] = n_sets
        if fit.endswith("pixelised"):
            counts[f"grid mesh noise {fit}"] = n_sets
        needed = 0
        for p in projections:
            for d in datasets:
                path = os.path.join(results, p, d, fit, "grid.json")
                try:
                    with open(path) as handle:
                        needed += json.load(handle)["max"]["delta_log_likelihood"] > 5
                except (OSError, KeyError, ValueError):
                    needed += 1
        counts[f"refine {fit}"] = needed
        refines[fit] = needed
    # A kind with no measured step borrows the median of the same step for the other model
    # with the same source (marked), else stays unknown.
    rows, total, unknown = [], 0.0, []
    for kind, count in counts.items():
        measured = groups.get(kind, [])
        note = ""
        if not measured:
            for other in ("ebpl", "decomposed"):
                for this in ("ebpl", "decomposed"):
                    if this in kind and other != this and groups.get(kind.replace(this, other)):
                        measured = groups[kind.replace(this, other)]
                        note = f"as {kind.replace(this, other)}"
        if not measured:
            rows.append(f"| {kind} | {count} | 0 | - | - | not measured |")
            if count:
                unknown.append(kind)
            continue
        m = median([v for v, _ in measured])
        wall_only = any(w for _, w in measured)
        total += m * count
        rows.append(f"| {kind} | {count} | {len(measured)} | {m:.1f} | {m * count:.0f} | "
                    f"{'; '.join(x for x in (note, 'wall, not CPU, for some' if wall_only else '') if x)} |")
    out = [f"## Projected CPU of the whole DAG ({len(projections)} projections x {len(datasets)} datasets x "
           f"{len(fits)} fits, {cells} cells a grid)", "",
           "From the medians of the steps measured so far (CPU where recorded); refines only where the "
           "grid's max Delta L > 5 (" + ", ".join(f"{f} {n}" for f, n in refines.items()) +
           "; a grid not yet made counts as refined).", "",
           f"Projected total: {total:.0f} CPU s ({total / 3600:.1f} CPU h); on 2 cores at least "
           f"{total / 7200:.1f} h of wall clock" + (f"; not measured at all: {', '.join(unknown)}" if unknown else "") + ".",
           "", "| step | count in the DAG | measured | median [s] | projected [s] | note |",
           "| --- | ---: | ---: | ---: | ---: | --- |"] + rows + [""]
    return "\n".join(out)


def search_cost_markdown(results, projections):
    """Where the nested searches' CPU goes (issue 9 item 7): every sampled search result of the DAG
    (schema sublens/result with iterations and information; optimised cells and baselines have
    none) grouped by search name. A nested search of K live points and information H nats runs
    about K (H + a few) iterations, each costing (slices) x (calls per slice) likelihood calls;
    its seconds are then K x H x slices x calls per slice x seconds per call, so the table shows
    which factor makes each search cost what it does."""
    runs = {}  # one entry per search run; a run reused by several chains is the same run
    for projection in projections:
        top = os.path.join(results, projection)
        for folder, subfolders, files in os.walk(top):
            subfolders.sort()
            for name in sorted(files):
                # smooth.json repeats a chain's last search.
                if not name.endswith(".json") or name.startswith(".") or name == "smooth.json":
                    continue
                result = read_result(os.path.join(folder, name))
                if result.get("schema") != "sublens/result" or not isinstance(result.get("sampler"), dict):
                    continue
                iterations, information = result.get("iterations"), result.get("information")
                calls, wall = result.get("calls"), result.get("wall_s")
                live = result["sampler"].get("live_points")
                slices = result["sampler"].get("slices")
                if not all(isinstance(v, (int, float)) and v > 0 for v in (iterations, information, calls, wall, live)):
                    continue
                # A search reused by another chain of the same dataset (fit-smooth --reuse-from,
                # the shared first-search/ and pixelised-source/) is one run.
                identity = (json.dumps(result.get("dataset"), sort_keys=True), result.get("search"),
                            calls, iterations, wall)
                insertion = result.get("insertion_index")
                insertion_z = (insertion.get("mean_z") if isinstance(insertion, dict) and not insertion.get("partial")
                               else None)
                run = runs.setdefault(identity, {
                    "search": str(result.get("search", name[:-5])), "chains": set(),
                    "row": {"live": live, "dim": len(result.get("parameters") or []), "information": information,
                            "iterations": iterations, "calls": calls, "wall": wall,
                            "slices": slices if isinstance(slices, (int, float)) and slices > 0 else None,
                            "insertion_z": insertion_z if isinstance(insertion_z, (int, float)) else None}})
                # The chain folder (<model>-<source>) names the model; a grid's cells sit in its cells/.
                chain_folder = os.path.dirname(folder) if os.path.basename(folder) == "cells" else folder
                if chain_folder != folder:
                    run["search"] = "grid cell"
                run["chains"].add(os.path.basename(chain_folder))
    groups = {}
    for run in runs.values():
        chains = run["chains"] - {"first-search", "pixelised-source"}
        label = next(iter(chains)) if len(chains) == 1 and len(run["chains"]) == 1 else "shared"
        groups.setdefault(f"{run['search']} ({label})", []).append(run["row"])
    if not groups:
        return ""
    def text(value, digits):
        return "-" if value is None else f"{value:.{digits}f}"
    rows = []
    for name, group in sorted(groups.items(), key=lambda item: -sum(r["wall"] for r in item[1])):
        per_iteration = [r["calls"] / r["iterations"] for r in group]
        per_slice = [r["calls"] / r["iterations"] / r["slices"] for r in group if r["slices"]]
        insertion = [r["insertion_z"] for r in group if r["insertion_z"] is not None]
        rows.append(f"| {name} | {len(group)} | {text(median(r['live'] for r in group), 0)} | "
                    f"{text(median(r['dim'] for r in group), 0)} | {text(median(r['information'] for r in group), 1)} | "
                    f"{text(median(r['iterations'] for r in group), 0)} | "
                    f"{text(median(r['iterations'] / (r['live'] * r['information']) for r in group), 2)} | "
                    f"{text(median(r['slices'] for r in group), 0)} | {text(median(per_iteration), 1)} | "
                    f"{text(median(per_slice), 2)} | {text(median(r['calls'] for r in group), 0)} | "
                    f"{text(median(1e3 * r['wall'] / r['calls'] for r in group), 2)} | "
                    f"{sum(r['wall'] for r in group):.0f} | "
                    f"{text(median(insertion) if insertion else None, 1)} |")
    out = ["## Where the nested searches' time goes", "",
           "Every sampled search result under " + ", ".join(f"`{p}/`" for p in projections) +
           " by search (grid cells and baselines only where they were sampled: the full profile maximises them); "
           "medians over the results. A search's seconds are K x H x (iterations / K H) x slices x "
           "(calls per slice) x (ms per call): K live points, H its information (prior to posterior, nats). "
           "ms per call is the search's wall time over its calls, so it includes the machine's load. "
           "Insertion z: the new points' mean rank among the live points against uniform, in standard "
           "errors (`insertion_index.mean_z`, Fowlie, Handley & Su 2020; ~0 for independent draws from "
           "the constrained prior, > 3 when the proposals leave new points too high in ln L).", "",
           "| search | results | K | free parameters | H [nats] | iterations | iterations / K H | slices | "
           "calls / iteration | calls / slice | calls | ms / call (wall) | total wall [s] | insertion z |",
           "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"] + rows + [""]
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", help="the DAG's results folder")
    parser.add_argument("--profile", default="?", help="profile name for the title")
    parser.add_argument("--json", help="also write the steps as JSON here")
    parser.add_argument("-o", "--output", required=True, help="markdown file to write")
    parser.add_argument("--exclude", action="append", default=[], metavar="FOLDER",
                        help="a folder under RESULTS that holds no DAG steps (comparison runs, another "
                             "profile's results); repeatable")
    parser.add_argument("--project", nargs=4, metavar=("PROJECTIONS", "DATASETS", "FITS", "CELLS"),
                        help="also project the whole DAG's CPU from the measured medians: space-separated "
                             "lists (\"p1 p2\" \"smooth m5e8 m5e9\" \"ebpl-pixelised ...\") and the cells a grid")
    args = parser.parse_args()
    if not os.path.isdir(args.results):
        fail(f"{args.results}: not a folder")
    steps = collect(args.results, args.exclude)
    if not steps:
        fail(f"{args.results}: no *.time files (run the DAG first)")
    text = markdown(steps, args.profile)
    if args.project:
        projections, datasets, fits, cells = args.project
        try:
            cells = int(cells)
        except ValueError:
            fail(f"--project CELLS: expected an integer, got {cells!r}")
        text += "\n" + projection_markdown(steps, args.results, projections.split(), datasets.split(), fits.split(), cells)
        costs = search_cost_markdown(args.results, projections.split())
        if costs:
            text += "\n" + costs
    # Provenance, as every output of the suite records it (tools/plot/provenance.py).
    text += (f"\nMade by `tools/report/timings.py` at commit "
             f"`{provenance.git_commit(os.path.dirname(os.path.abspath(__file__)))}`: `{provenance.command_line()}`\n")
    with open(args.output, "w") as handle:
        handle.write(text)
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"schema": "sublens/timings", "version": 1, "profile": args.profile, "steps": steps},
                      handle, indent=1)


if __name__ == "__main__":
    main()
