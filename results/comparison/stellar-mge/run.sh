#!/usr/bin/env bash
# The <projection>/smooth decomposed-parametric chain of the full DAG with the galaxy's own
# stellar MGE (results/<p>/mge-stars.json, mge-fit's output) as the stars, times one free Psi,
# in place of fit-light's 3 cored Sersics; then its 5 x 5 grid with the full profile's options.
# Run from a worktree whose results/ holds the DAG's p<n>/smooth (dataset and first search):
#   results/comparison/stellar-mge/run.sh p2 [BIN]
set -euo pipefail
P=${1:?projection, e.g. p2}
B=${2:-bin}
out=results/comparison/stellar-mge/$P/smooth/decomposed-parametric
ds=results/$P/smooth/dataset.fits
G="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100"
C="--seed 1 --threads 1 -q"
mkdir -p "$out"
[[ -f $out/smooth.json ]] || scripts/timed.sh $out/smooth.json $B/fit-smooth $ds --model decomposed --source parametric \
  --pipeline experiments/pipelines/parametric-decomposed.json --stellar results/$P/mge-stars.json \
  --reuse-from results/$P/smooth/first-search $C -o $out
[[ -f $out/baseline.json ]] || scripts/timed.sh $out/baseline.json $B/grid-search $ds $out/smooth.json --baseline $G $C -o $out
for c in $(seq 0 24); do
  [[ -f $out/cells/$c.json ]] || scripts/timed.sh $out/cells/$c.json $B/grid-search $ds $out/smooth.json --cell $c $G $C -o $out
done
[[ -f $out/grid.json ]] || scripts/timed.sh $out/grid.json $B/grid-search $ds $out/smooth.json --collect $G \
  --repolish-cells 25 --repolish-above -1e300 $C -o $out
