#!/usr/bin/env bash
# Injection and recovery (issue 6 item 5), decomposed lens: simulate, fit with fit-smooth from wide
# priors, and require every free parameter's truth inside its 99% interval and chi^2/N
# inside 1 +- 3 sqrt(2/N) (scripts/injection-recovery.sh; 50 x 50 pixels at 0.1", Table 1
# noise, a 2 x 2 sub-grid in simulation and fit, 50 live points, one slice per parameter).
set -uo pipefail
INJECTION_CHECK=1 exec bash "$SUBLENS_ROOT/scripts/injection-recovery.sh" decomposed "$PWD/injection"
