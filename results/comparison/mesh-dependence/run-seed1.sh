#!/usr/bin/env bash
# p1/smooth decomposed + pixelised with the brightness meshes' KMeans seed 1 (a third mesh):
# the chain from the committed first searches, the full profile's grid (cells on two
# processes), the collect and the mesh noise.
set -euo pipefail
cd /work/c5/tree
p=p1; d=smooth
F=results/$p/$d/decomposed-pixelised-seed1
t0=$(date +%s)
/usr/bin/time -f "fit-smooth %U %e" bin/fit-smooth results/$p/$d/dataset.fits --model decomposed --source pixelised --pipeline experiments/pipelines/pixelised-decomposed-seed1.json --stellar results/$p/light.json --reuse-from results/$p/$d/first-search --external-priors results/$p/$d/decomposed-parametric/smooth.json --reuse-from results/$p/$d/pixelised-source --seed 1 --threads 1 -o $F
opts="--cells-per-side 5 --half-extent 1.0 --cell-search optimise --polish-method bobyqa --polish-calls 3000 --live-points 50 --baseline-live-points 100 --surrogate-interpolation delaunay --surrogate-polish-calls 1500 --optimise-macro-step 0.02 --optimise-polish-starts 1 --seed 1 --threads 1 -q -o $F"
in="results/$p/$d/dataset.fits $F/smooth.json"
/usr/bin/time -f "baseline %U %e" bin/grid-search $in --baseline $opts
cells() { for k in "$@"; do /usr/bin/time -f "cell $k %U %e" bin/grid-search $in --cell $k $opts; done; }
cells $(seq 0 2 24) & cells $(seq 1 2 24); wait
/usr/bin/time -f "collect %U %e" bin/grid-search $in --collect $opts --repolish-cells 25 --repolish-above -1e300 --repolish-cells-from-baseline 3000
/usr/bin/time -f "mesh-noise %U %e" bin/grid-search $in --mesh-noise 50 $opts
echo "done in $(( $(date +%s) - t0 )) s"
