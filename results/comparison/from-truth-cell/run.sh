#!/bin/sh
# The refine of a DAG grid started from the true subhalo's cell instead of the grid's maximum
# (refine --from-cell): does the likelihood hold a subhalo where the grid's cell found none?
# Run from a results tree that holds the DAG's datasets and grids (the FITS are not in git):
#   run.sh PROJECTION DATASET FIT CELL [BIN]
# e.g. run.sh p2 m5e9 ebpl-pixelised 3 bin
set -eu
p=$1 d=$2 fit=$3 cell=$4 bin=${5:-bin}
out=results/comparison/from-truth-cell/$p/$d/$fit
mkdir -p "$out"
# The DAG's refine settings (experiments/profiles/full.mk, REFINE_OPTIONS) and the truth.
scripts/timed.sh "$out/refine.json" "$bin/refine" "results/$p/$d/dataset.fits" "results/$p/$d/$fit/grid.json" \
  --from-cell "$cell" --truth "results/$p/$d/truth.json" --live-points 50 --slices-per-dimension 1 \
  --polish-calls 5000 --polish-method bobyqa --seed 1 --threads 1 -q -o "$out"
