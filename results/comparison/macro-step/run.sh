#!/usr/bin/env bash
# Optimised grid cells of the full DAG with larger first steps for the macro model
# (grid-search --optimise-macro-step), against the DAG's (twice the smooth fit's posterior sd),
# on the cells of <projection>/<dataset>/<fit> named on the command line: the baseline and
# those cells, each in results/comparison/macro-step/<p>/<dataset>/<fit>/step-<U>/. The smooth
# fit is the DAG's (results/<p>/<dataset>/<fit>/smooth.json with its adapt image).
#   results/comparison/macro-step/run.sh p1 m5e9 ebpl-pixelised "0 0.02 0.05" "14 19" [BIN]
set -euo pipefail
P=${1:?projection}; D=${2:?dataset}; F=${3:?fit}; STEPS=${4:?steps, e.g. "0 0.02 0.05"}; CELLS=${5:?cells, e.g. "14 19"}
B=${6:-bin}
ds=results/$P/$D/dataset.fits
smooth=results/$P/$D/$F/smooth.json
G="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100"
C="--seed 1 --threads 1 -q"
for u in $STEPS; do
  out=results/comparison/macro-step/$P/$D/$F/step-$u
  mkdir -p "$out/cells"
  [[ -f $out/baseline.json ]] || scripts/timed.sh $out/baseline.json $B/grid-search $ds $smooth --baseline $G \
    --optimise-macro-step $u $C -o $out
  for c in $CELLS; do
    [[ -f $out/cells/$c.json ]] || scripts/timed.sh $out/cells/$c.json $B/grid-search $ds $smooth --cell $c $G \
      --optimise-macro-step $u $C -o $out
  done
done
/usr/bin/python3 - "$P" "$D" "$F" "$STEPS" "$CELLS" <<'PY'
import json, sys
p, d, f, steps, cells = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(), sys.argv[5].split()
print(f"| {p}/{d}/{f}: first macro step | baseline max ln L | " + " | ".join(f"cell {c}: Delta L (calls)" for c in cells) + " |")
print("| --- | ---: | " + " | ".join("---:" for _ in cells) + " |")
for u in steps:
    out = f"results/comparison/macro-step/{p}/{d}/{f}/step-{u}"
    base = json.load(open(f"{out}/baseline.json"))["max_log_likelihood"]
    row = []
    for c in cells:
        cell = json.load(open(f"{out}/cells/{c}.json"))
        row.append(f"{cell['max_log_likelihood'] - base:.1f} ({cell['calls']})")
    label = "2 sd (the DAG's)" if float(u) == 0 else u
    print(f"| {label} | {base:.1f} | " + " | ".join(row) + " |")
PY
