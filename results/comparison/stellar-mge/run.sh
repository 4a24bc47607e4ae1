#!/usr/bin/env bash
# The <projection>/<dataset> decomposed chain of the full DAG with the galaxy's own stellar MGE
# (results/<p>/mge-stars.json, mge-fit's output) as the stars, times one free Psi, in place of
# fit-light's 3 cored Sersics; then its 5 x 5 grid with the full profile's options, and the
# refine when the grid's maximum Delta lnL is above 5 (as the DAG).
# Run (at a commit with experiments/reproduce.mk's print-%, which gives the full profile's options)
# from a worktree whose results/ holds the DAG's <p>/<dataset> (dataset, truth, first
# search and, for the pixelised source, the pixelised source stage):
#   results/comparison/stellar-mge/run.sh p2 [BIN] [DATASET] [SOURCE]
# DATASET: smooth (default), m5e8, m5e9; SOURCE: parametric (default) or pixelised.
set -euo pipefail
P=${1:?projection, e.g. p2}
B=${2:-bin}
D=${3:-smooth}
S=${4:-parametric}
out=results/comparison/stellar-mge/$P/$D/decomposed-$S
ds=results/$P/$D/dataset.fits
# The full profile's settings, as the DAG passes them (experiments/reproduce.mk print-%).
setting() { make -s --no-print-directory PROFILE=full "print-$1"; }
G="$(setting GRID_ALL_OPTIONS)"
reuse="--reuse-from results/$P/$D/first-search"
C="--seed 1 --threads 1 -q"
if [[ $S == pixelised ]]; then
  G="$G $(setting GRID_PIXELISED_OPTIONS)"
  # The DAG's pixelised collects add a second start per cell (since 2026-12-15); the p1/m5e9 run
  # here was collected before that, its second start is in p1/m5e9/decomposed-pixelised/second-start/.
  collect_pixelised="$(setting GRID_PIXELISED_COLLECT_OPTIONS)"
  # As the DAG (experiments/reproduce.mk external_priors): the pixelised mass search takes Psi's,
  # the NFW's and the shear's priors from the parametric-source decomposed fit of the same
  # dataset, here the one with the same stellar MGE (from Table 2's broad priors it ends in a
  # needle NFW, Psi at its 0.8 bound, thousands of nats below a good fit).
  parametric=results/comparison/stellar-mge/$P/$D/decomposed-parametric
  mkdir -p "$parametric"
  [[ -f $parametric/smooth.json ]] || scripts/timed.sh $parametric/smooth.json $B/fit-smooth $ds --model decomposed \
    --source parametric --pipeline experiments/pipelines/parametric-decomposed.json --stellar results/$P/mge-stars.json \
    --reuse-from results/$P/$D/first-search $C -o $parametric
  reuse="$reuse --reuse-from results/$P/$D/pixelised-source --external-priors $parametric/smooth.json"
fi
mkdir -p "$out"
[[ -f $out/smooth.json ]] || scripts/timed.sh $out/smooth.json $B/fit-smooth $ds --model decomposed --source $S \
  --pipeline experiments/pipelines/$S-decomposed.json --stellar results/$P/mge-stars.json \
  $reuse $C -o $out
[[ -f $out/baseline.json ]] || scripts/timed.sh $out/baseline.json $B/grid-search $ds $out/smooth.json --baseline $G $C -o $out
for c in $(seq 0 24); do
  [[ -f $out/cells/$c.json ]] || scripts/timed.sh $out/cells/$c.json $B/grid-search $ds $out/smooth.json --cell $c $G $C -o $out
done
[[ -f $out/grid.json ]] || scripts/timed.sh $out/grid.json $B/grid-search $ds $out/smooth.json --collect $G \
  $(setting GRID_COLLECT_OPTIONS) ${collect_pixelised:-} $C -o $out
[[ -f $out/refine.json ]] || scripts/timed.sh $out/refine.json $B/refine $ds $out/grid.json \
  --truth results/$P/$D/truth.json --only-if-above "$(setting REFINE_THRESHOLD)" $(setting REFINE_OPTIONS) $C -o $out
