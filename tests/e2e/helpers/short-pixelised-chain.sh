#!/usr/bin/env bash
# A short pixelised chain for the e2e tests (fit_smooth_restore.sh, grid_mesh_noise.sh):
# scripts/injection-recovery.sh's ebpl-pixelised case on a 40 x 40 image with few live points
# (magnification mesh, KMeans brightness mesh + adaptive regularisation on the first one's adapt
# image, then the eBPL + shear search on the second's). ~30 s CPU.
#   short-pixelised-chain.sh DIR     writes DIR/ (data.fits, pipeline.json, fit/...) and DIR.err
set -uo pipefail
dir="${1:?usage: short-pixelised-chain.sh DIR}"
INJECTION_CHECK=0 INJECTION_PEAK_SNR=40 INJECTION_LIVE_POINTS=10 INJECTION_MESH_LIVE_POINTS=10 \
  INJECTION_SOURCE_PIXELS=100 INJECTION_MESH_SHAPE=10 INJECTION_SIZE=40 INJECTION_MASK_RADIUS=1.8 \
  bash "$SUBLENS_ROOT/scripts/injection-recovery.sh" ebpl-pixelised "$dir" > "$dir.json" 2> "$dir.err" \
  || { tail -5 "$dir.err" >&2; echo "FAIL: the chain (scripts/injection-recovery.sh)" >&2; exit 1; }
