#!/usr/bin/env bash
set -euo pipefail
cd /work/chain1
t0=$(date +%s)
/usr/bin/time -f "fit-smooth %U %e" bin/fit-smooth results/p1/m5e9/dataset.fits --model ebpl --source pixelised --pipeline experiments/pipelines/pixelised-ebpl.json --stellar results/p1/light.json --reuse-from results/p1/m5e9/first-search --reuse-from results/p1/m5e9/pixelised-source --seed 1 --threads 1 -o results/p1/m5e9/ebpl-pixelised
opts="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100 --surrogate-interpolation delaunay --surrogate-polish-calls 1500 --optimise-macro-step 0.02 --optimise-polish-starts 1 --seed 1 --threads 1 -q -o results/p1/m5e9/ebpl-pixelised"
in="results/p1/m5e9/dataset.fits results/p1/m5e9/ebpl-pixelised/smooth.json"
/usr/bin/time -f "baseline %U %e" bin/grid-search $in --baseline $opts
for k in $(seq 0 24); do
  /usr/bin/time -f "cell $k %U %e" bin/grid-search $in --cell $k $opts
done
/usr/bin/time -f "collect %U %e" bin/grid-search $in --collect $opts --repolish-cells 25 --repolish-above -1e300 --repolish-cells-from-baseline 3000
/usr/bin/time -f "mesh-noise %U %e" bin/grid-search $in --mesh-noise 50 $opts
echo "done in $(( $(date +%s) - t0 )) s"
