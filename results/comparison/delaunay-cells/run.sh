#!/usr/bin/env bash
# A pixelised smooth fit's 5 x 5 grid on the Delaunay (barycentric) likelihood of its own mesh
# (grid-search --source-interpolation delaunay): the full profile's cell options with one
# BOBYQA run a cell (--optimise-log10-masses 9) and the collect's 25 macro-model repolishes.
# The smooth fit is the DAG's (results/<p>/smooth/<fit>/smooth.json, copied beside the grid;
# its adapt image stays where the DAG wrote it). Run from the DAG's worktree:
#   results/comparison/delaunay-cells/run.sh p1 decomposed-pixelised [BIN]
set -euo pipefail
P=${1:?projection}; F=${2:?fit, e.g. decomposed-pixelised}; B=${3:-bin}
out=results/comparison/delaunay-cells/$P/smooth/$F
ds=results/$P/smooth/dataset.fits
G="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100"
D="--source-interpolation delaunay --optimise-log10-masses 9"
C="--seed 1 --threads 1 -q"
mkdir -p "$out/cells"
[[ -f $out/smooth.json ]] || cp results/$P/smooth/$F/smooth.json $out/smooth.json
[[ -f $out/baseline.json ]] || scripts/timed.sh $out/baseline.json $B/grid-search $ds $out/smooth.json --baseline $G $C $D -o $out
for c in $(seq 0 24); do
  [[ -f $out/cells/$c.json ]] || scripts/timed.sh $out/cells/$c.json $B/grid-search $ds $out/smooth.json --cell $c $G $C $D -o $out
done
[[ -f $out/grid.json ]] || scripts/timed.sh $out/grid.json $B/grid-search $ds $out/smooth.json --collect $G \
  --repolish-cells 25 --repolish-above -1e300 $C $D -o $out
[[ -f $out/fig6_delta_l.png ]] || /usr/bin/python3 tools/plot/fig6_delta_l_map.py \
  --grid "$P smooth $F (Delaunay)=$out/grid.json" --truth results/$P/smooth/truth.json -o $out/fig6_delta_l.png
