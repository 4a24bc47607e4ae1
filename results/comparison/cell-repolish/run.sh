#!/usr/bin/env bash
# Re-collect a finished grid of the DAG with a second start for every cell
# (grid-search --collect --repolish-cells-from-baseline CALLS), leaving the DAG's files alone:
# the fit folder is copied to WORK (its FITS too: the collect reads the smooth fit's), collected
# there with the full profile's options, and the new grid.json (+ its .time) goes to
# results/comparison/cell-repolish/<p>/<dataset>/<fit>/. Run from the DAG's worktree (at a commit with
# experiments/reproduce.mk's print-%, which gives the profile's options):
#   results/comparison/cell-repolish/run.sh p2 m5e9 ebpl-pixelised [BIN] [WORK] [CALLS]
set -euo pipefail
P=${1:?projection}; D=${2:?dataset}; F=${3:?fit, e.g. ebpl-pixelised}
B=${4:-bin}; W=${5:-work/cell-repolish}; CALLS=${6:-3000}
src=results/$P/$D/$F
out=results/comparison/cell-repolish/$P/$D/$F
work=$W/$P/$D/$F
[[ -f $src/grid.json ]] || { echo "cell-repolish: $src/grid.json missing" >&2; exit 1; }
[[ -f $out/grid.json ]] && exit 0
# The full profile's settings, as the DAG passes them (experiments/reproduce.mk print-%).
setting() { make -s --no-print-directory PROFILE=full "print-$1"; }
G="$(setting GRID_ALL_OPTIONS)"
[[ $F == *-pixelised ]] && G="$G $(setting GRID_PIXELISED_OPTIONS)"
mkdir -p "$work" "$out"
cp -a "$src/." "$work/"
rm -f "$work/grid.json" "$work/grid.fits" "$work/grid.json.time" "$work/refine.json"
scripts/timed.sh "$work/grid.json" "$B/grid-search" results/$P/$D/dataset.fits "$work/smooth.json" --collect $G \
  $(setting GRID_COLLECT_OPTIONS) --repolish-cells-from-baseline "$CALLS" --seed 1 --threads 1 -q -o "$work"
cp -p "$work/grid.json" "$work/grid.json.time" "$out/"
