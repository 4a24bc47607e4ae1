#!/usr/bin/env bash
# Calibration of the smooth fits' posteriors (`make bench`; issue 6 item 5): the coverage of
# scripts/injection-coverage.sh for both parametric cases, truths drawn from the fit's priors,
# INJECTION_COVERAGE_DRAWS (10) draws each at the injection's settings (50 live points, one
# slice per free parameter, 2 x 2 sub-grid). One JSON summary line per case: the fraction of
# truths inside their 68% and 99% intervals against 0.68 and 0.99 (binomial sd given).
# Measured (results/bench/injection-coverage.md): at 50 live points both are too narrow.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/sublens-coverage.XXXXXX")"
trap 'rm -rf "$work"' EXIT
draws="${INJECTION_COVERAGE_DRAWS:-10}"
# The misses split by the true source core (results/bench/injection-coverage.md).
export COVERAGE_SPLIT="${COVERAGE_SPLIT-source.radius_break<0.005}"
status=0
for case_name in ebpl decomposed; do
  bash "$root/scripts/injection-coverage.sh" "$case_name" "$work/$case_name" "$draws" || status=1
done
exit $status
