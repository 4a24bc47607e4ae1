#!/usr/bin/env bash
# Injection and recovery through the real tools (issue 6 item 5) as a benchmark of the fit's
# accuracy and cost (`make bench`): scripts/injection-recovery.sh for both smooth mass models
# with a parametric source at the benchmark's settings (4 x 4 sub-grid in simulation and fit,
# 50 live points, one slice per free parameter), and the eBPL lens with a pixelised source
# (the short chain ending in the mesh/regularisation refit, INJECTION_REFIT=1). One JSON line per case (with the recovered-versus-true table); the
# tests (tests/e2e/injection_*.sh) run the same script with a 2 x 2 sub-grid and assert.
# Knobs: the INJECTION_* variables of scripts/injection-recovery.sh.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/sublens-injection.XXXXXX")"
trap 'rm -rf "$work"' EXIT
export INJECTION_SUB_GRID="${INJECTION_SUB_GRID:-4}"
status=0
for case_name in ebpl decomposed; do
  bash "$root/scripts/injection-recovery.sh" "$case_name" "$work/$case_name" || status=1
done
INJECTION_REFIT="${INJECTION_REFIT:-1}" bash "$root/scripts/injection-recovery.sh" ebpl-pixelised \
  "$work/ebpl-pixelised" || status=1
exit $status
