#!/usr/bin/env bash
# Optimised grid cells of a pixelised fit on the Delaunay surrogate (grid-search
# --surrogate-interpolation delaunay), against the DAG's nearest-cell cells: the baseline and
# the cells named on the command line, for each first macro step, with one polish start
# (the full profile's choice) or three, each in
# results/comparison/surrogate-cells/<p>/<dataset>/<fit>/surrogate-step-<U>[-1start]/.
# The smooth fit is the DAG's (results/<p>/<dataset>/<fit>/smooth.json with its adapt image).
# Run from the DAG's worktree:
#   results/comparison/surrogate-cells/run.sh p1 m5e9 ebpl-pixelised "0.02 0.05 0.1" "19 14" 1 [BIN]
set -euo pipefail
P=${1:?projection}; D=${2:?dataset}; F=${3:?fit}; STEPS=${4:?steps, e.g. "0.02 0.05"}; CELLS=${5:?cells, e.g. "19 14"}
STARTS=${6:-1}; B=${7:-bin}
ds=results/$P/$D/dataset.fits
smooth=results/$P/$D/$F/smooth.json
G="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100"
S="--surrogate-interpolation delaunay --surrogate-polish-calls 1500"
C="--seed 1 --threads 1 -q"
for u in $STEPS; do
  out=results/comparison/surrogate-cells/$P/$D/$F/surrogate-step-$u$([[ $STARTS == 1 ]] && echo -1start)
  extra=$([[ $STARTS == 1 ]] && echo "--optimise-polish-starts 1")
  mkdir -p "$out/cells"
  [[ -f $out/baseline.json ]] || scripts/timed.sh $out/baseline.json $B/grid-search $ds $smooth --baseline $G $S \
    --optimise-macro-step $u $extra $C -o $out
  for c in $CELLS; do
    [[ -f $out/cells/$c.json ]] || scripts/timed.sh $out/cells/$c.json $B/grid-search $ds $smooth --cell $c $G $S \
      --optimise-macro-step $u $extra $C -o $out
  done
done
/usr/bin/python3 - "$P" "$D" "$F" "$STEPS" "$CELLS" "$STARTS" <<'PY'
import json, sys
p, d, f, steps, cells, starts = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4].split(), sys.argv[5].split(), sys.argv[6]
print(f"| {p}/{d}/{f}: first macro step ({starts} start) | baseline ln L (surrogate) | " +
      " | ".join(f"cell {c}: Delta L (surrogate Delta L; calls; m200 [1e9])" for c in cells) + " |")
print("| --- | ---: | " + " | ".join("---:" for _ in cells) + " |")
for u in steps:
    out = f"results/comparison/surrogate-cells/{p}/{d}/{f}/surrogate-step-{u}" + ("-1start" if starts == "1" else "")
    base = json.load(open(f"{out}/baseline.json"))
    b, bs = base["max_log_likelihood"], base["surrogate"]["max_log_likelihood"]
    row = []
    for c in cells:
        cell = json.load(open(f"{out}/cells/{c}.json"))
        row.append(f"{cell['max_log_likelihood'] - b:.1f} ({cell['surrogate']['max_log_likelihood'] - bs:.1f}; "
                   f"{cell['calls']}; {cell['max_likelihood']['subhalo.m200'] / 1e9:.2f})")
    print(f"| {u} | {b:.1f} ({bs:.1f}) | " + " | ".join(row) + " |")
PY
