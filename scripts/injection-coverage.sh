#!/usr/bin/env bash
# Coverage of the parametric injections' posteriors (issue 6 item 5): truths drawn from the
# fit's own priors, one noise realisation each, fitted by scripts/injection-recovery.sh CASE
# (INJECTION_TRUTH_DRAW = INJECTION_NOISE_SEED = 1..N). For a calibrated posterior each truth
# falls inside its 68% (99%) interval with probability 0.68 (0.99) over such draws, ridges or
# not; a single fixed truth need not (injection-recovery.sh's notes on the Psi ridge).
#   scripts/injection-coverage.sh CASE WORKDIR [N (10)] [FIRST (1)]     CASE = ebpl | decomposed
# Other INJECTION_* knobs pass through (e.g. INJECTION_LIVE_POINTS). Each draw's JSON line goes
# to WORKDIR/draws.jsonl (a draw already there is not rerun: resumable); the summary, one JSON
# line, to stdout: per parameter and over all, the fraction inside 68% and 99% with the binomial
# sd expected for calibration, and (decomposed) max ln L - ln L at the truth (~k/2).
# COVERAGE_SPLIT="PARAMETER<VALUE" (e.g. "source.radius_break<0.005") adds the same fractions for
# the draws whose true PARAMETER is below VALUE and for the rest ("split" in the summary): which
# truths the misses come from.
set -uo pipefail
case_name="${1:?usage: injection-coverage.sh ebpl|decomposed WORKDIR [N] [FIRST]}"
work="${2:?usage: injection-coverage.sh ebpl|decomposed WORKDIR [N] [FIRST]}"
count="${3:-10}"
first="${4:-1}"
[[ "$case_name" == ebpl || "$case_name" == decomposed ]] \
  || { echo "injection-coverage: CASE must be ebpl or decomposed, got '$case_name'" >&2; exit 1; }
here="$(cd "$(dirname "$0")" && pwd)"
python="${PYTHON:-/usr/bin/python3}"
mkdir -p "$work" || { echo "injection-coverage: cannot make $work" >&2; exit 1; }
draws="$work/draws.jsonl"
touch "$draws"
for ((d = first; d < first + count; ++d)); do
  if grep -q "\"truth_draw\": $d," "$draws"; then continue; fi
  echo "injection-coverage: draw $d" >&2
  line=$(INJECTION_TRUTH_DRAW=$d INJECTION_NOISE_SEED=$d INJECTION_CHECK=0 \
         bash "$here/injection-recovery.sh" "$case_name" "$work/draw-$d" 2> "$work/draw-$d.err") \
    || { echo "injection-coverage: draw $d failed (see $work/draw-$d.err)" >&2; exit 1; }
  echo "$line" >> "$draws"
done
"$python" - "$draws" "$first" "$count" "$case_name" <<'PY'
import json, math, os, sys
path, first, count, case = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
lines = [json.loads(l) for l in open(path) if l.strip()]
lines = [l for l in lines if first <= l.get("truth_draw", -1) < first + count]
per = {}
for line in lines:
    for row in line["table"]:
        entry = per.setdefault(row["parameter"], {"n": 0, "inside_68": 0, "inside_99": 0})
        entry["n"] += 1
        entry["inside_68"] += row["inside_68"]
        entry["inside_99"] += row["inside_99"]
total = {k: sum(e[k] for e in per.values()) for k in ("n", "inside_68", "inside_99")}
n = total["n"]


def fractions(subset):
    rows = [row for line in subset for row in line["table"]]
    checks = len(rows)
    return {"draws": len(subset), "checks": checks,
            "inside_68": sum(r["inside_68"] for r in rows), "inside_99": sum(r["inside_99"] for r in rows),
            "fraction_68": sum(r["inside_68"] for r in rows) / checks if checks else None,
            "fraction_99": sum(r["inside_99"] for r in rows) / checks if checks else None}


split = None
rule = os.environ.get("COVERAGE_SPLIT", "")
if rule:
    if "<" not in rule:
        sys.exit(f"injection-coverage: COVERAGE_SPLIT must read PARAMETER<VALUE, got '{rule}'")
    parameter, bound = rule.split("<", 1)
    try:
        bound = float(bound)
    except ValueError:
        sys.exit(f"injection-coverage: COVERAGE_SPLIT's bound must be a number, got '{bound}'")
    def truth_of(line):
        for row in line["table"]:
            if row["parameter"] == parameter:
                return row["true"]
        sys.exit(f"injection-coverage: COVERAGE_SPLIT names {parameter}, which draw "
                 f"{line.get('truth_draw')} does not fit")
    below = [l for l in lines if truth_of(l) < bound]
    above = [l for l in lines if truth_of(l) >= bound]
    split = {"rule": rule, "below": fractions(below), "at_or_above": fractions(above)}
excess = [l["max_log_likelihood"] - l["log_likelihood_at_truth"] for l in lines if "log_likelihood_at_truth" in l]
summary = {"name": f"injection/{case}_parametric/coverage", "draws": len(lines),
           "live_points": lines[0]["live_points"] if lines else None,
           "slices": lines[0]["slices"] if lines else None,
           "calls_median": sorted(l["calls"] for l in lines)[len(lines) // 2] if lines else None,
           "checks": n,
           "inside_68": total["inside_68"], "expected_68": 0.68 * n, "sd_68": math.sqrt(n * 0.68 * 0.32),
           "inside_99": total["inside_99"], "expected_99": 0.99 * n, "sd_99": math.sqrt(n * 0.99 * 0.01),
           "truth_excess_median": sorted(excess)[len(excess) // 2] if excess else None,
           "truth_excess": excess,
           "draws_all_inside_99": sum(all(r["inside_99"] for r in l["table"]) for l in lines),
           "per_parameter": per}
if split:
    summary["split"] = split
    for side in ("below", "at_or_above"):
        f = split[side]
        if f["checks"]:
            print(f"  {rule} {side}: {f['draws']} draws, 68% {f['inside_68']}/{f['checks']} = {f['fraction_68']:.2f}, "
                  f"99% {f['inside_99']}/{f['checks']} = {f['fraction_99']:.2f}", file=sys.stderr)
for name, e in per.items():
    print(f"  {name:28s} inside 68%: {e['inside_68']:3d}/{e['n']}   99%: {e['inside_99']:3d}/{e['n']}", file=sys.stderr)
print(f"  all: 68% {total['inside_68']}/{n} (expected {0.68 * n:.1f} +- {summary['sd_68']:.1f}), "
      f"99% {total['inside_99']}/{n} (expected {0.99 * n:.1f} +- {summary['sd_99']:.1f}); "
      f"max ln L - ln L(truth) median {summary['truth_excess_median']}", file=sys.stderr)
print(json.dumps(summary))
PY
