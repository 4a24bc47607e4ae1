#!/usr/bin/env bash
# Copies the reference outputs of a tiny DAG run (make PROFILE=tiny RESULTS=DIR experiments)
# into tests/reference/dag/results. Usage: tests/reference/dag/update.sh DIR
set -euo pipefail
run="${1:?usage: update.sh RESULTS_DIR_OF_A_TINY_RUN}"
here="$(cd "$(dirname "$0")" && pwd)"
[[ -f "$run/claims.json" ]] || { echo "update.sh: $run/claims.json: missing (run the tiny DAG first)" >&2; exit 1; }
rm -rf "$here/results"
cd "$run"
for file in p1/mge-stars.json p1/mge-dark.json p1/light.json p1/report.json p1/*/truth.json \
            p1/*/*/smooth.json p1/*/*/baseline.json p1/*/*/grid.json p1/*/*/refine.json claims.json; do
  mkdir -p "$here/results/$(dirname "$file")"
  cp "$file" "$here/results/$file"
done
echo "update.sh: $(find "$here/results" -name '*.json' | wc -l) files copied"
