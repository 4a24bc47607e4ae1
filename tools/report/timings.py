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
    return wall, rss, command, cpu


def kind_of(command):
    words = command.split()
    tool = words[0] if words else "?"
    if tool.startswith("python"):
        script = next((w for w in words[1:] if w.endswith(".py")), "?")
        return "figure/report: " + os.path.basename(script)
    if tool == "grid-search":
        for flag, name in (("--baseline", "baseline"), ("--cell", "cell"), ("--collect", "collect")):
            if flag in words:
                return f"grid-search {name}"
    return tool


def collect(results):
    steps = []
    for folder, subfolders, files in os.walk(results):
        # Another profile's results inside this one's (the full profile writes to results/,
        # which also holds results/quick/): a folder with its own .settings is not ours.
        subfolders[:] = sorted(d for d in subfolders
                               if not os.path.isdir(os.path.join(folder, d, ".settings")))
        for name in sorted(files):
            if name.endswith(".time") and not name.startswith("."):
                path = os.path.join(folder, name)
                wall, rss, command, cpu = parse(path)
                target = os.path.relpath(path[: -len(".time")], results)
                steps.append({"target": target, "kind": kind_of(command), "wall_s": wall, "max_rss_kb": rss,
                              "cpu_s": cpu})
    return steps


ORDER = ["galaxy", "kappa-map", "mge-fit", "fit-light", "simulate", "fit-smooth", "grid-search baseline",
         "grid-search cell", "grid-search collect", "refine", "compare"]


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
    out.append("")
    return "\n".join(out)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("results", help="the DAG's results folder")
    parser.add_argument("--profile", default="?", help="profile name for the title")
    parser.add_argument("--json", help="also write the steps as JSON here")
    parser.add_argument("-o", "--output", required=True, help="markdown file to write")
    args = parser.parse_args()
    if not os.path.isdir(args.results):
        fail(f"{args.results}: not a folder")
    steps = collect(args.results)
    if not steps:
        fail(f"{args.results}: no *.time files (run the DAG first)")
    text = markdown(steps, args.profile)
    with open(args.output, "w") as handle:
        handle.write(text)
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"schema": "sublens/timings", "version": 1, "profile": args.profile, "steps": steps},
                      handle, indent=1)


if __name__ == "__main__":
    main()
