#!/usr/bin/env bash
# Injection and recovery (issue 6 item 5), decomposed lens: three known cored-Sersic stars
# (mass-to-light 1) + an elliptical NFW + shear, simulated and fitted from wide priors with the
# stars from --stellar and Psi free (scripts/injection-recovery.sh; 50 x 50 pixels at 0.1",
# Table 1 noise, 2 x 2 sub-grid, one slice per parameter), requiring every free parameter's
# truth inside its 99% interval and chi^2/N inside 1 +- 3 sqrt(2/N), as the eBPL case.
# At 400 live points (measured 2026-12-24: 17 of 17 inside 99%, 1.62M calls, ~220 s CPU; on
# Table 1's geometry 17 of 17 too, 2.09M calls). At the pipelines' 50 live points the
# posterior along the Psi - kappa_s - r_s - e2 - gamma1 ridge is too narrow and off the truth
# (11 of 17 on Table 1's geometry, ln Z 7.3 nats above the 400-live-point value), which
# INJECTION_CRITERION=likelihood (chi^2/N and ln L at the truth) passes and this test would not.
set -uo pipefail
INJECTION_LIVE_POINTS=400 INJECTION_CHECK=1 exec bash "$SUBLENS_ROOT/scripts/injection-recovery.sh" decomposed "$PWD/injection"
