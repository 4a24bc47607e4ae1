#!/usr/bin/env bash
set -euo pipefail
cd /tmp/drift
opts="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100 --surrogate-interpolation delaunay --surrogate-polish-calls 1500 --optimise-macro-step 0.02 --optimise-polish-starts 1 --seed 1 --threads 1 -q -o results/p2/smooth/ebpl-pixelised"
in="results/p2/smooth/dataset.fits results/p2/smooth/ebpl-pixelised/smooth.json"
t0=$(date +%s)
/usr/bin/time -f "baseline %U %e" bin/grid-search $in --baseline $opts
for k in $(seq 0 24); do
  [[ -f results/p2/smooth/ebpl-pixelised/cells/$k.json ]] && continue
  /usr/bin/time -f "cell $k %U %e" bin/grid-search $in --cell $k $opts
done
/usr/bin/time -f "collect %U %e" bin/grid-search $in --collect $opts --repolish-cells 25 --repolish-above -1e300 --repolish-cells-from-baseline 3000
echo "done in $(( $(date +%s) - t0 )) s"
