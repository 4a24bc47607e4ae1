#!/usr/bin/env bash
# Re-collect a finished grid of the DAG with a second start for every cell
# (grid-search --collect --repolish-cells-from-baseline CALLS), leaving the DAG's files alone:
# the fit folder is copied to WORK (its FITS too: the collect reads the smooth fit's), collected
# there with the full profile's options, and the new grid.json (+ its .time) goes to
# results/comparison/cell-repolish/<p>/<dataset>/<fit>/. Run from the DAG's worktree:
#   results/comparison/cell-repolish/run.sh p2 m5e9 ebpl-pixelised [BIN] [WORK] [CALLS]
set -euo pipefail
P=${1:?projection}; D=${2:?dataset}; F=${3:?fit, e.g. ebpl-pixelised}
B=${4:-bin}; W=${5:-work/cell-repolish}; CALLS=${6:-3000}
src=results/$P/$D/$F
out=results/comparison/cell-repolish/$P/$D/$F
work=$W/$P/$D/$F
[[ -f $src/grid.json ]] || { echo "cell-repolish: $src/grid.json missing" >&2; exit 1; }
[[ -f $out/grid.json ]] && exit 0
G="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100"
[[ $F == *-pixelised ]] && G="$G --surrogate-interpolation delaunay --surrogate-polish-calls 1500 --optimise-macro-step 0.02 --optimise-polish-starts 1"
mkdir -p "$work" "$out"
cp -a "$src/." "$work/"
rm -f "$work/grid.json" "$work/grid.fits" "$work/grid.json.time" "$work/refine.json"
scripts/timed.sh "$work/grid.json" "$B/grid-search" results/$P/$D/dataset.fits "$work/smooth.json" --collect $G \
  --repolish-cells 25 --repolish-above -1e300 --repolish-cells-from-baseline "$CALLS" --seed 1 --threads 1 -q -o "$work"
cp -p "$work/grid.json" "$work/grid.json.time" "$out/"
