#!/usr/bin/env bash
# Injection and recovery of a smooth lens through the real tools (issue 6 item 5; issue 7
# item 5 for the pixelised source):
#   scripts/injection-recovery.sh CASE WORKDIR     CASE = ebpl | decomposed | ebpl-pixelised
#  * ebpl: simulate a broken_power_law + shear lens and Table 1's cored Sersic source, fit
#    broken_power_law + shear + cored Sersic with fit-smooth;
#  * decomposed: three known cored-Sersic stars (mass_to_light 1) + an elliptical NFW + shear;
#    fit the decomposed model (the stars from --stellar with free Psi) + nfw + shear + cored
#    Sersic;
#  * ebpl-pixelised: the ebpl case's lens and source, simulated on a 4 x 4 sub-grid (the
#    inversion's, Table 1), fitted with a pixelised source by a short chain (paper 3.2,
#    notes/pyautolens.md 7): (1) magnification mesh INJECTION_MESH_SHAPE^2 (16^2) + constant
#    regularisation and (2) brightness mesh of INJECTION_SOURCE_PIXELS (300) KMeans centres of
#    (1)'s model image (weight floor 0.3, power 1) + adaptive regularisation, both with the mass
#    FIXED at the truth (where the parametric searches would hand it over) and
#    INJECTION_MESH_LIVE_POINTS (20); (3) the eBPL + shear search ("injection") from the ebpl
#    case's wide boxes with (2)'s mesh and coefficients fixed, on (1)'s adapt image;
#    INJECTION_REFIT=1 adds (4) the mesh/regularisation refit with (3)'s maximum-likelihood
#    mass fixed (smooth.json keeps (3)'s posterior). INJECTION_INTERPOLATION: delaunay
#    (barycentric, the default: ln L continuous in the mass) or nearest_cell (the paper's).
#    Only the lens and shear parameters are free in (3), so only they are checked; chi^2/N
#    must lie in a sanity bound instead of the band (below).
# Then every free parameter's truth must lie inside its 99% interval and chi^2/N inside
# 1 +- 3 sqrt(2/N). Prints one JSON line (stdout) and the table (stderr); exits 1 when the
# recovery fails and INJECTION_CHECK=1 (the tests), 0 otherwise (the benchmark reports).
# INJECTION_CRITERION (decomposed only): marginal (the default: every truth inside its 99%
# interval) or likelihood (chi^2/N and the truth's ln L decide; below).
#
# Small configuration: a 50 x 50 image at 0.1" with Table 1's noise (S/N 80), a 2.2" mask
# (INJECTION_SIZE, INJECTION_PIXEL_SCALE, INJECTION_MASK_RADIUS; Table 1's: 120, 0.05, 3.0).
# Knobs (environment): INJECTION_LIVE_POINTS (50), INJECTION_SLICES (0: one slice per free
# parameter), INJECTION_SUB_GRID (2; the simulation uses the same sub-grid as the fit unless
# INJECTION_SIMULATION_SUB_GRID says otherwise), INJECTION_NOISE_MAP (expected_counts),
# INJECTION_SEED (1: the fit's), INJECTION_NOISE_SEED (the simulation's noise, 3 for the ebpl
# cases and 4 for decomposed), INJECTION_PEAK_SNR (80: Table 1's peak S/N; a lower one scales the
# source's intensity down at the same exposure and sky, i.e. a fainter source).
# INJECTION_SOURCE_EFFECTIVE_RADIUS (0.11"), INJECTION_SOURCE_SERSIC_INDEX (2) and
# INJECTION_SOURCE_CORE (0.01"): the simulated cored Sersic source's shape (Table 1's by default);
# INJECTION_PSF_SIGMA (0.1"; Table 1's is 0.05" at 0.05" pixels). INJECTION_METHOD (the sampler's
# default): slice, walk (the paper's dynesty rwalk: INJECTION_SLICES walks, 5 when 0 and
# INJECTION_SLICES_PER_DIMENSION=0), uniform or auto.
#
# What the settings do (measured 2026-12-13, 50 live points): with one slice per free
# parameter every eBPL truth is inside its 99% interval (chi^2/N 0.928 on the 4 x 4 sub-grid,
# 176k calls; 0.925 on 2 x 2, 178k calls); with 5 slices the search stalled in a local mode
# (chi^2/N 1.97); on a 17-D correlated Gaussian 5 slices bias ln Z by +8.5 nats, 17 by -0.5.
# The decomposed case at 50-300 live points is not recovered (2 x 2 sub-grid; at 400 it is, below): chi^2/N 0.989 and ln L at the
# truth 9.0 below the maximum (typical for 17 parameters), but 7 truths fall outside their 99%
# intervals at 50 live points (Mahalanobis^2 of the truth 1556), 6 with 2 slices per
# parameter, 3 at 100 live points, still 3 at 300 (1.24M calls, 18 min: Psi [1.017, 1.198],
# the source intensity and core just outside); the exact NFW series changed nothing.
# Why (measured 2026-12-13): the posterior has two separated regions of near-equal peak
# likelihood. Straight from the maximum (Psi 1.14, dark e2 -0.077, kappa_s 0.046) to the truth
# (Psi 1, e2 -0.014, kappa_s 0.06) ln L falls by 31, 89, 108, 63 at 0.2, 0.4, 0.6, 0.8 of the
# way; with Psi restricted to [0.8, 1.07] the fit finds the truth's region (max ln L only 1.3
# below the global one; Psi 1.01 [0.95, 1.07], e2, kappa_s, r_s, gamma1 recovered, but not the
# source's intensity, Sersic index and core, a second degenerate set: 14 of 17), while the
# full-prior runs keep only the Psi ~ 1.15 region (Psi in [1.07, 1.2] alone: 9 of 17). A correlated slice chain from a live
# point rarely crosses between them, so at 50-100 live points the live set drifts into one;
# the same drift shows on a curved 17-D ridge with a known answer (results/bench/
# sampler-curved.md: ln Z +4.8 nats and the posterior too narrow at 50 live points, near
# right only at 400).
# Sampler or realisation? (measured 2026-12-14, 200 live points, one slice per parameter,
# noise seed 4): Psi in [0.8, 1.07] alone ln Z_a = 6246.87 +- 0.45 (721k calls, 159 s CPU;
# 15 of 17, kappa_s and r_s out), Psi in [1.07, 1.2] ln Z_b = 6250.50 +- 0.54 (697k calls,
# 141 s; 13 of 17), equal peaks (max ln L 6308.2, 6308.3). Weighted by their prior widths
# (0.27, 0.13 of 0.4) the truth's region holds 5.2% of the full posterior (2.7-10% at 1
# sigma): it belongs inside the 99% intervals, so at 50 live points the sampler loses a part
# that matters (for Psi). But the two runs merged with those weights (the full posterior) still
# leave 3 truths out: dark e2 [-0.167, -0.030] (true -0.014), kappa_s [0.039, 0.055] (0.06),
# gamma1 [-0.013, 0.029] (0.03); Psi [0.990, 1.199] and r_s [18.7, 49.7] include theirs.
# Over noise seeds (INJECTION_NOISE_SEED 1, 2, 3; 100 live points, 340-370k calls, 61-75 s
# CPU; chi^2/N 1.019, 0.989, 0.964): 13, 15, 15 of 17, always in the same direction (kappa_s
# low and r_s high against the r_s prior's top in all three, seed 1 also Psi 1.13, e2, gamma1
# and the source x centre): not noise but the posterior's mass lying along the
# Psi - kappa_s - r_s - e2 - gamma1 ridge away from the truth (its Occam volume: Z_b / Z_a per
# unit prior is e^3.6 at equal peak likelihood), with ln L at the truth typical (9.6 below the
# maximum). Clustering the live points (sampler Settings::clustering, "clustering": true here
# with INJECTION_CLUSTERING=1) does not apply: at 100 live points Psi is one continuous ridge
# (0.96-1.18), not two separated modes. Table 1's size does not change it (measured
# 2026-12-13: INJECTION_SIZE=120 INJECTION_PIXEL_SCALE=0.05 INJECTION_MASK_RADIUS=3.0, 100 live
# points, noise seed 4: 488k calls, 630 s CPU, chi^2/N 0.989, 12 of 17 inside 99%: dark
# centre_y, e2 and kappa_s, gamma1 and the source's e2 out, the same directions; ln L at the
# truth 5.4 below the maximum, ~8.5 expected).
# That reading was wrong: it is the sampler (measured 2026-12-24, eec658c, noise seed 4). At
# 400 live points every truth is inside its 99% interval, on this small configuration (17 of
# 17, 1.62M calls, 221 s CPU, ln L at the truth 9.5 below the maximum) and on Table 1's
# geometry (17 of 17, 2.09M calls, ~1730 s, chi^2/N 0.987, Psi 1.015 [0.917, 1.125], r_s 31
# [18, 50]); the same Table 1 data at 50 live points leave 6 out (Psi 1.06 [1.02, 1.14], r_s 29
# [25, 35], kappa_s, dark e2 and centre_y, gamma1), with ln Z 7.3 nats above the 400-live
# value (47234.6 +- 1.0 against 47227.3 +- 0.4) and insertion ranks that look fine (KS p 0.90):
# the live set drifts into part of the ridge and the sampler does not see it. The earlier
# restricted-prior runs, merged, carried the same drift. So both cases are tested on their
# marginal intervals (tests/e2e/injection_ebpl.sh at 50 live points,
# tests/e2e/injection_decomposed.sh at 400); INJECTION_CRITERION=likelihood (chi^2/N in the
# band and ln L at the truth within half the chi^2_k 99% quantile of the maximum, the marginal
# misses reported) is the check that passes at 50; `make bench` reports both cases. INJECTION_SLICES_PER_DIMENSION (1) sets the slices per free
# parameter when INJECTION_SLICES is 0; INJECTION_PSI_PRIOR "low,high" the stars'
# mass_to_light box (0.8,1.2); INJECTION_CLUSTERING=1 the sampler's per-cluster volumes;
# INJECTION_ENSEMBLE_STEPS (0) the ensemble refinement of the posterior (sampler/ensemble.hpp).
# Over truths drawn from the priors (INJECTION_TRUTH_DRAW; scripts/injection-coverage.sh,
# results/bench/injection-coverage.md, measured 2026-12-14) the 50-live-point posteriors are too
# narrow for both models: 51% (eBPL) and 43% (decomposed) of the truths inside their 68%
# intervals, 90% and 78% inside 99%, with the likelihood exact (the model at the truth equals the
# noiseless simulation inside the mask) and max ln L - E_post[ln L] 4.4 where the converged
# ensemble gives 7.1. INJECTION_ENSEMBLE_STEPS=3000 raises eBPL to 58% and 94%; 200 live points
# to the same at 5x the calls; 400 live points give nominal coverage on 4 draws (69%, 97%) at
# 10x, and ln Z 5-12 nats below the 50-live-point runs'.
# The pixelised case at Table 1's S/N 80 is not recovered (measured 2026-12-13, 25 live points
# in the mass search, ~30-37k calls, 3.5 ms CPU a call, the whole fit 130 s CPU): with delaunay
# 6 of 10 lens/shear truths inside their 99% intervals (lens centre ~2 mas off, e2, gamma1 out;
# chi^2/N 0.81), with nearest_cell 1 of 10 (slopes 0.03/0.96 for 0.3/1.1; chi^2/N 0.79). Not
# the sampler: its best point beats the truth's ln L (the brightness search's maximum, same mesh
# and coefficients) by 28.5 (delaunay) and 49.1 (nearest_cell) nats, against ~5 for an unbiased
# 10-parameter likelihood, so at S/N 80 the pixelised fit's bias, not the noise, sets the error
# budget (below: not the pixel count alone; tests/unit/pipeline/pixelised_chain_test.cpp uses
# S/N 25 for it). 50 live points change nothing (68.7k calls: 6 of 10, +27.3 nats); 600
# source pixels (22 x 22 magnification mesh) halve the excess (+13.4 nats; 8 of 10, the
# Einstein radius 0.9025 [0.9003, 0.9048] and gamma1 [0.0227, 0.0293] just outside; 25k calls,
# 241 s CPU). `make bench` reports this configuration (the defaults).
# A fainter source is recovered for the right reason (measured 2026-12-13, delaunay, 25 live
# points, fit seed 1; "excess" = max ln L - ln L at the truth, k/2 = 5 expected; sum z^2 =
# sum over the 10 parameters of ((posterior mean - truth)/sd)^2, ~10 when the bias is below
# the statistical error; CPU = the whole fit-smooth run):
#   peak S/N  pixels  noise seed  inside 99%  excess  sum z^2 (max |z|)  chi^2/N  calls  CPU s
#     80        300       3         6/10      +28.5     95.3 (5.05)      0.808    28.6k   164
#     40        300       3        10/10      +14.9      8.2 (1.83)      0.853    22.9k   116
#     40        300       4        10/10      +10.8      7.8 (2.21)      0.872    21.2k   119
#     40        300       5        10/10       +9.2     12.1 (2.11)      0.863    21.1k   102
#     40        600       3         9/10      +10.3     19.9 (2.90 e1)   0.833    23.0k   257
#     25        300       3        10/10      +12.4     12.3 (1.65)      0.880    19.1k   124
# At S/N 80 the parameter offsets are up to 5 sd (a bias growing as S/N^2 against the errors);
# at 40 and 25 they are within ~2 sd, 30 of 30 truths inside over three noise seeds. The excess
# keeps a floor of ~+5-10 nats over k/2 that does not fall from S/N 40 to 25, so it is not that
# bias (which would fall 2.6-fold); likely the likelihood's roughness as the mesh is re-traced
# with the mass (a best point on a rough surface gains a few nats; not measured further); the
# intervals do not show it. The 600-pixel run's e1 (0.0877 [0.0702, 0.1049] for 0.1094) is
# likely seed 3's low e1 (0.095 in the 300-pixel run) with a narrower posterior; one seed only.
# tests/e2e/injection_pixelised.sh is therefore peak S/N 40, 300 pixels, delaunay, 25 live
# points (noise seed 3, ~2 min CPU).
# At S/N 80 the bias is not the source pixel count alone (measured 2026-12-13, delaunay, 25 live
# points; the 600-pixel row is the run above, its z's not kept):
#   pixels  noise seed  inside 99%  excess  sum z^2 (max |z|)   chi^2/N  calls  CPU s
#    300        3         6/10      +28.5     95.3 (5.0 e1)      0.808    28.6k   164
#    300        4         8/10      +31.0     61.0 (5.3 cy)      0.870    27.8k   142
#    600        3         8/10      +13.4       -                  -       25k    241
#   1000        3         6/10      +19.2    116.0 (8.6 cy)      0.737    28.4k   723
#   1000 nearest_cell 3   3/10      +29.0     88.4 (5.9 e2)      0.698    30.3k   559
# The same offsets come back for both noise seeds and for 300 and 1000 pixels: lens centre
# (-2, -3) mas (z -2.3..-3.4 and -4.4..-8.6), e2 and gamma1 low (z -1.7..-4.1), so a systematic
# of the pixelised fit at this S/N that more pixels do not remove (the posterior narrows, the
# offsets stay). At S/N 40 (posteriors ~3.5 times wider) the same offsets would be ~2 sd; the
# three seeds there show centre_y -2.4, +0.7, +0.5 mas instead, so the offset itself depends on
# the S/N (small at 40, ~3 mas at 80), as a bias from the fit's choices would. Not identified;
# candidates: the adaptive regularisation's smoothing of the compact (r_e 0.11", n 2, 0.01"
# core) source, the 4 x 4 sub-grid's sampling of its cusp, the mesh re-tracing with the mass.
# The paper's choice (nearest-cell, ~1000 pixels) at S/N 80 (last row) has the same offsets and
# more (e1, Einstein radius, gamma2 out too): its macro model is expected to be biased by
# several sd at Table 1's S/N, with the best point ~24 nats above the truth's ln L beyond k/2,
# the size of the paper's Delta L detection threshold (10) and of its false positives (~25), so
# part of a subhalo's Delta L there could be this bias. This mock is smaller than Table 1's
# (0.1" pixels, 2.2" mask), so the numbers are indicative only.
# It is the source's compactness on this mock's 0.1" pixels (measured 2026-12-14, delaunay,
# 300 pixels, 25 live points): an extended source (INJECTION_SOURCE_EFFECTIVE_RADIUS=0.3,
# INJECTION_SOURCE_SERSIC_INDEX=1) at the same peak S/N 80 is recovered, 10 of 10 for noise
# seeds 3 and 4, excess +6.5 and +8.9, chi^2/N 0.79 and 0.80, 27k calls, 134-146 s CPU.
# On Table 1's geometry (INJECTION_SIZE=120 INJECTION_PIXEL_SCALE=0.05 INJECTION_MASK_RADIUS=3
# INJECTION_PSF_SIGMA=0.05, 30 x 30 + 1000 pixels, Table 1's source, S/N 80, noise seed 3)
# at 25 live points the Delaunay search ended with ln L at the truth only 2.9 below its best
# point (chi^2/N 0.944, N 11304), but it had missed the maximum (below) and kept one mode
# (outer slope 1.27 [1.24, 1.30], break radius 0.23; its samples with outer slope in [1.10,
# 1.15) reach ln L 223 below the truth's), so 5 of 10 truths fall outside 99% (38.8k calls,
# 1105 s CPU); nearest_cell
# there: excess +99.8, 4 of 10 (50.8k calls, 936 s CPU), the rough likelihood's maximum.
# With 100 live points (Delaunay, the same data) the search finds a higher maximum (ln L
# 45105.0, 13.8 above the 25-live one) and 9 of 10 truths inside 99%: only the inner slope,
# 0.206 [0.079, 0.272] for 0.3, just outside (outer slope 1.05 [0.96, 1.20], break radius 0.16
# [0.11, 0.21]); excess +16.7, chi^2/N 0.941, 182k calls, 4708 s CPU. So at Table 1's size and
# S/N the Delaunay pixelised fit recovers the macro model to within its 99% intervals but for
# the least constrained slope, given live points enough to hold its curved posterior.
# A noise map from the noisy counts (the paper software's) correlates sigma with the noise and biases the fluxes low (source intensity 2.65 for a true 2.92), a property of that
# data: the default here is sigma from the expected counts.
# The priors are wide boxes about the truth (in the paper's chain the SIE search narrows
# them; here the searches start where that one would leave them).
set -uo pipefail
case_name="${1:?usage: injection-recovery.sh ebpl|decomposed|ebpl-pixelised WORKDIR}"
work="${2:?usage: injection-recovery.sh ebpl|decomposed|ebpl-pixelised WORKDIR}"
bin="${SUBLENS_BIN:?SUBLENS_BIN must name the bin/ folder}"
export SUBLENS_BIN="$bin"
python="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }
[[ "$case_name" == ebpl || "$case_name" == decomposed || "$case_name" == ebpl-pixelised ]] \
  || fail "case must be ebpl, decomposed or ebpl-pixelised, got '$case_name'"
mkdir -p "$work" && cd "$work" || fail "cannot enter $work"

export INJECTION_CASE="$case_name"
"$python" - <<'PY' || fail "writing the settings"
import json, math, os
env = lambda key, default: os.environ.get(key, default)
case = os.environ["INJECTION_CASE"]
fit_sub_grid = int(env("INJECTION_SUB_GRID", "2"))
# The pixelised source's inversion always traces a 4 x 4 sub-grid (inversion::InversionSettings,
# Table 1; the likelihood's sub_grid is ignored there), so its data are simulated at 4 x 4.
simulation_sub_grid = env("INJECTION_SIMULATION_SUB_GRID", "4" if case == "ebpl-pixelised" else str(fit_sub_grid))
settings = {"schema": "sublens/simulate-settings", "version": 1,
            "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30.0,
                       "intensity": 2.0,
                       "effective_radius": float(env("INJECTION_SOURCE_EFFECTIVE_RADIUS", "0.11")),
                       "sersic_index": float(env("INJECTION_SOURCE_SERSIC_INDEX", "2.0")),
                       "radius_break": float(env("INJECTION_SOURCE_CORE", "0.01")), "gamma": 0.0, "alpha": 2.0},
            "image": {"pixel_scale": float(env("INJECTION_PIXEL_SCALE", "0.1")), "size": int(env("INJECTION_SIZE", "50")),
                      "sub_grid": int(simulation_sub_grid)},
            "psf": {"sigma": float(env("INJECTION_PSF_SIGMA", "0.1")), "half_width_sigmas": 3.0},
            "noise": {"exposure_time": 8000.0, "sky": 0.1,
                      "peak_snr": float(env("INJECTION_PEAK_SNR", "80")),
                      "noise_map_from": env("INJECTION_NOISE_MAP", "expected_counts")},
            "central_image": {"radius_einstein_fraction": 0.3, "noise_factor": 10000.0}}
json.dump(settings, open("settings.json", "w"))
model = lambda mass: {"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5}, "mass": mass}
shear = {"type": "shear", "gamma1": 0.03, "gamma2": -0.02}
u = lambda a, b: {"uniform": [a, b]}
source = {"type": "cored_sersic", "name": "source", "centre": [u(0.0, 0.16), u(-0.11, 0.05)],
          "e1": u(0.0, 0.6), "e2": u(-0.3, 0.3), "intensity": {"log_uniform": [0.01, 100.0]},
          "effective_radius": u(0.03, 0.3), "sersic_index": u(0.8, 4.0), "radius_break": u(0.0, 0.05)}
shear_prior = {"type": "shear", "name": "shear", "gamma1": u(-0.07, 0.13), "gamma2": u(-0.12, 0.08)}
def sampler_settings(live_points):
    sampler = {"live_points": live_points, "dlogz": 0.5}
    if env("INJECTION_METHOD", ""):
        sampler["method"] = env("INJECTION_METHOD", "")
    if env("INJECTION_CLUSTERING", "0") == "1":
        sampler["clustering"] = True
    if int(env("INJECTION_ENSEMBLE_STEPS", "0")) > 0:
        sampler["ensemble_steps"] = int(env("INJECTION_ENSEMBLE_STEPS", "0"))
    if int(env("INJECTION_SLICES", "0")) > 0:
        sampler["slices"] = int(env("INJECTION_SLICES", "0"))
    else:
        sampler["slices_per_dimension"] = float(env("INJECTION_SLICES_PER_DIMENSION", "1"))
    return sampler
live_points = int(env("INJECTION_LIVE_POINTS", "50"))
def pipeline(mass):
    return {"schema": "sublens/pipeline", "version": 1,
            "likelihood": {"mask_radius": float(env("INJECTION_MASK_RADIUS", "2.2")), "sub_grid": fit_sub_grid},
            "searches": [{"name": "injection", "sampler": sampler_settings(live_points),
                          "model": {"schema": "sublens/model", "version": 1, "mass": mass + [shear_prior],
                                    "source": source}}]}
true_lens = {"type": "broken_power_law", "centre": [0.02, -0.01], "q": 0.8, "phi": 40.0,
             "einstein_radius": 0.9, "inner_slope": 0.3, "outer_slope": 1.1, "break_radius": 0.2}
ebpl_prior = {"type": "broken_power_law", "name": "lens", "centre": [u(-0.08, 0.12), u(-0.11, 0.09)],
              "e1": u(-0.2, 0.4), "e2": u(-0.3, 0.3), "einstein_radius": u(0.7, 1.1),
              "inner_slope": u(0.0, 0.5), "outer_slope": u(0.6, 1.5), "break_radius": u(0.01, 0.4)}
def pixelised_pipeline():
    # The paper's chain (section 3.2, notes/pyautolens.md section 7) cut to what the mass
    # search needs: the parametric searches would hand over a mass near the truth, so the two
    # mesh searches start from it (mass FIXED at the truth), then the eBPL + shear search with
    # the wide boxes of the parametric case and the source fixed at the brightness search's
    # maximum-likelihood mesh and coefficients, on the magnification fit's adapt image.
    interpolation = env("INJECTION_INTERPOLATION", "delaunay")
    side = int(env("INJECTION_MESH_SHAPE", "16"))
    pixels = int(env("INJECTION_SOURCE_PIXELS", "300"))
    log_u = {"log_uniform": [1e-3, 1e4]}
    magnification = {"type": "pixelised", "name": "source", "mesh": "magnification", "mesh_shape": [side, side],
                     "interpolation": interpolation,
                     "regularisation": {"type": "constant", "coefficient": log_u}}
    brightness = {"type": "pixelised", "name": "source", "mesh": "brightness", "pixels": pixels,
                  "interpolation": interpolation, "weight_floor": 0.3, "weight_power": 1.0,
                  "regularisation": {"type": "adaptive", "inner": log_u, "outer": log_u,
                                     "signal_scale": u(0.0, 1.0)}}
    fixed_mass = [dict(true_lens, name="lens"), dict(shear, name="shear")]
    mesh_live = int(env("INJECTION_MESH_LIVE_POINTS", "20"))
    search = lambda name, mass, src, live, **links: dict(
        {"name": name, "sampler": sampler_settings(live),
         "model": {"schema": "sublens/model", "version": 1, "mass": mass, "source": src}}, **links)
    searches = [search("magnification", fixed_mass, magnification, mesh_live),
                search("brightness", fixed_mass, brightness, mesh_live, adapt_image_from="magnification"),
                search("injection", [ebpl_prior, shear_prior], brightness, live_points,
                       source_from="brightness", adapt_image_from="magnification")]
    if env("INJECTION_REFIT", "0") == "1":
        # (4) the mesh and coefficients refitted with the mass search's maximum-likelihood mass
        # fixed and its model image as adapt image; smooth.json keeps the mass search's posterior.
        searches.append(search("refit", [ebpl_prior, shear_prior], brightness, mesh_live,
                               priors_from="injection", fix=["lens.*", "shear.*"], adapt_image_from="injection"))
    return {"schema": "sublens/pipeline", "version": 1,
            "likelihood": {"mask_radius": float(env("INJECTION_MASK_RADIUS", "2.2")), "sub_grid": fit_sub_grid}, "searches": searches}
# INJECTION_TRUTH_DRAW (ebpl and decomposed): a truth drawn from the fit's own priors, seeded
# by it, for the coverage study (scripts/injection-coverage.sh): over draws from the prior, a
# calibrated posterior holds each truth inside its 68% (99%) interval 68% (99%) of the time,
# ridges or not; a single fixed truth need not be (the decomposed ridge's Occam volume, above).
# The source intensity is not drawn: simulate sets it from the peak S/N (its log-uniform prior
# over four decades is flat about it).
draw = env("INJECTION_TRUTH_DRAW", "")
if draw:
    import random
    if case == "ebpl-pixelised":
        raise SystemExit("INJECTION_TRUTH_DRAW: only the ebpl and decomposed cases draw truths")
    rng = random.Random(int(draw))
    ud = lambda box: rng.uniform(*box["uniform"])
    def shape(e1, e2):
        f = math.hypot(e1, e2)
        return (1 - f) / (1 + f), math.degrees(0.5 * math.atan2(e1, e2))
    def draw_shear():
        return {"type": "shear", "gamma1": ud(shear_prior["gamma1"]), "gamma2": ud(shear_prior["gamma2"])}
    def draw_source():
        q, phi = shape(ud(source["e1"]), ud(source["e2"]))
        settings["source"].update({"centre": [ud(source["centre"][0]), ud(source["centre"][1])], "q": q, "phi": phi,
                                   "effective_radius": ud(source["effective_radius"]),
                                   "sersic_index": ud(source["sersic_index"]), "radius_break": ud(source["radius_break"])})
        json.dump(settings, open("settings.json", "w"))
if case in ("ebpl", "ebpl-pixelised"):
    if draw:
        q, phi = shape(ud(ebpl_prior["e1"]), ud(ebpl_prior["e2"]))
        true_lens = {"type": "broken_power_law", "centre": [ud(ebpl_prior["centre"][0]), ud(ebpl_prior["centre"][1])],
                     "q": q, "phi": phi, "einstein_radius": ud(ebpl_prior["einstein_radius"]),
                     "inner_slope": ud(ebpl_prior["inner_slope"]), "outer_slope": ud(ebpl_prior["outer_slope"]),
                     "break_radius": ud(ebpl_prior["break_radius"])}
        shear = draw_shear()
        draw_source()
    json.dump(model([true_lens, shear]), open("lens.json", "w"))
    json.dump(pipeline([ebpl_prior]) if case == "ebpl" else pixelised_pipeline(), open("pipeline.json", "w"))
else:
    stars = [{"type": "cored_sersic", "centre": [0.0, 0.0], "q": q, "phi": phi, "intensity": i,
              "effective_radius": re, "sersic_index": n, "radius_break": 0.0, "gamma": 0.0, "alpha": 2.0,
              "mass_to_light": 1.0}
             for q, phi, i, re, n in [(0.6, 20.0, 1.6, 0.3, 0.9), (0.7, 30.0, 0.08, 1.5, 0.6), (0.85, 35.0, 0.01, 4.0, 0.5)]]
    json.dump(model(stars), open("stars.json", "w"))
    json.dump(model([{"type": "nfw", "centre": [0.01, 0.02], "q": 0.85, "phi": 50.0, "kappa_s": 0.06,
                      "scale_radius": 20.0}, shear]), open("dark.json", "w"))
    # INJECTION_PSI_PRIOR "low,high" (default 0.8,1.2): the stars' mass_to_light box, to fit one
    # region of the posterior at a time (their evidences weigh the regions of the full prior).
    psi_low, psi_high = (float(v) for v in env("INJECTION_PSI_PRIOR", "0.8,1.2").split(","))
    kappa_s_prior = {"log_uniform": [0.01, 1.0]}
    if draw:
        # kappa_s's box is narrowed to [0.02, 0.15] (drawn and fitted alike): above it the halo's
        # Einstein radius leaves the 2.2" mask.
        kappa_s_prior = {"log_uniform": [0.02, 0.15]}
        psi = rng.uniform(psi_low, psi_high)
        for star in stars:
            star["mass_to_light"] = psi
        q_dark, phi_dark = shape(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3))
        dark_truth = {"type": "nfw", "centre": [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)], "q": q_dark,
                      "phi": phi_dark, "kappa_s": math.exp(rng.uniform(math.log(0.02), math.log(0.15))),
                      "scale_radius": rng.uniform(10.0, 50.0)}
        shear_truth = draw_shear()
        draw_source()
        json.dump(model(stars), open("stars.json", "w"))
        json.dump(model([dark_truth, shear_truth]), open("dark.json", "w"))
    json.dump(pipeline([{"type": "stellar", "name": "stars", "mass_to_light": u(psi_low, psi_high)},
                        {"type": "nfw", "name": "dark", "centre": [u(-0.1, 0.1), u(-0.1, 0.1)],
                         "e1": u(-0.3, 0.3), "e2": u(-0.3, 0.3), "kappa_s": kappa_s_prior,
                         "scale_radius": u(10.0, 50.0)}]),
              open("pipeline.json", "w"))
PY

seed="${INJECTION_SEED:-1}"
# INJECTION_NOISE_SEED: the simulation's noise realisation (default 3 for the eBPL cases, 4 for
# the decomposed one, as measured below).
# /usr/bin/time records the fit's CPU seconds (user + system) and wall seconds in cpu.txt.
timed() { /usr/bin/time -f '%U %S %e' -o cpu.txt "$@"; }
if [[ "$case_name" == ebpl || "$case_name" == ebpl-pixelised ]]; then
  source_kind=parametric
  [[ "$case_name" == ebpl-pixelised ]] && source_kind=pixelised
  "$bin/simulate" --lens lens.json --settings settings.json --seed "${INJECTION_NOISE_SEED:-3}" -q -o data.fits --truth truth.json \
    || fail "simulate (eBPL)"
  timed "$bin/fit-smooth" data.fits --model ebpl --source "$source_kind" --pipeline pipeline.json --seed "$seed" -q \
    -o fit 2> fit-err.txt || { cat fit-err.txt; fail "fit-smooth ($case_name)"; }
else
  "$bin/simulate" --lens stars.json --lens dark.json --settings settings.json --seed "${INJECTION_NOISE_SEED:-4}" -q -o data.fits \
    --truth truth.json || fail "simulate (decomposed)"
  timed "$bin/fit-smooth" data.fits --model decomposed --source parametric --stellar stars.json \
    --pipeline pipeline.json --seed "$seed" -q -o fit 2> fit-err.txt || { cat fit-err.txt; fail "fit-smooth (decomposed)"; }
fi

"$python" - <<'PY'
import json, math, os, sys
case = os.environ["INJECTION_CASE"]
names = ["stars", None, None, "dark", "shear"] if case == "decomposed" else ["lens", "shear"]
def ellipticity(q, phi):
    f = (1 - q) / (1 + q)
    return f * math.sin(math.radians(2 * phi)), f * math.cos(math.radians(2 * phi))
model = json.load(open("truth.json"))["model"]
truth = {}
for profile, name in zip(model["mass"], names):
    if name is None:
        continue
    for key, value in profile.items():
        if key == "centre":
            truth[name + ".centre_x"], truth[name + ".centre_y"] = value
        elif key == "q":
            truth[name + ".e1"], truth[name + ".e2"] = ellipticity(value, profile["phi"])
        elif key not in ("type", "phi"):
            truth[name + "." + key] = value
source = model["source"][0] if isinstance(model["source"], list) else model["source"]
truth["source.centre_x"], truth["source.centre_y"] = source["centre"]
truth["source.e1"], truth["source.e2"] = ellipticity(source["q"], source["phi"])
for key in ("intensity", "effective_radius", "sersic_index", "radius_break"):
    truth["source." + key] = source[key]

result = json.load(open("fit/smooth.json"))
fit = result["fit"]
n = fit["pixels"]
chi2n = fit["chi_squared"] / n
band = 3 * math.sqrt(2 / n)
failures = []
print(f"{case}: chi^2/N {chi2n:.4f} (1 +- {band:.4f}), N {n}, calls {result['calls']}, "
      f"max ln L {result['max_log_likelihood']:.2f}", file=sys.stderr)
pixelised = case == "ebpl-pixelised"
if not pixelised and abs(chi2n - 1) > band:
    failures.append(f"chi^2/N {chi2n:.4f}")
if pixelised:
    # The reconstruction absorbs noise, so the parametric band does not apply. A regularised
    # linear fit with S source pixels removes at most S degrees of freedom (its effective
    # number, the trace of the response matrix, is below S), so E[chi^2] >= N - S; and the
    # model cannot fit worse than a correct one by more than the band unless the mass or the
    # mesh is wrong. Outside [1 - S/N - band, 1 + band] the fit is broken, whatever the intervals.
    source_pixels = int(os.environ.get("INJECTION_SOURCE_PIXELS", "300"))
    low, high = 1 - source_pixels / n - band, 1 + band
    print(f"  pixelised sanity bound on chi^2/N: [{low:.4f}, {high:.4f}]", file=sys.stderr)
    if not low <= chi2n <= high:
        failures.append(f"chi^2/N {chi2n:.4f} outside [{low:.4f}, {high:.4f}]")
rows = []
for name, entry in result["posterior"].items():
    if entry.get("fixed"):
        continue
    if name not in truth:
        failures.append(f"no truth for {name}")
        continue
    lo, hi = entry["interval_99"]
    inside = lo <= truth[name] <= hi
    row = {"parameter": name, "true": truth[name], "median": entry["median"], "interval_99": [lo, hi],
           "inside_99": inside}
    if "interval_68" in entry:
        row["interval_68"] = entry["interval_68"]
        row["inside_68"] = entry["interval_68"][0] <= truth[name] <= entry["interval_68"][1]
    rows.append(row)
    print(f"  {name:28s} true {truth[name]:+.5f}  median {entry['median']:+.5f}  "
          f"99% [{lo:+.5f}, {hi:+.5f}] {'ok' if inside else 'OUTSIDE'}", file=sys.stderr)
    if not inside:
        failures.append(name)
# The likelihood at the truth (the parametric cases): the same search with every parameter
# fixed at its true value but Psi (decomposed) or the Einstein radius (eBPL), which keeps a box
# of +-1e-7 of it (a search needs one free parameter). max ln L - that is ~ k/2 for an unbiased likelihood and a sampler
# that found the maximum; above half the chi^2_k 99% quantile the fit is wrong (a likelihood
# that differs from the simulation's, or a missed mode), whatever the marginal intervals say.
truth_excess = None
if case in ("decomposed", "ebpl"):
    import subprocess
    pipeline = json.load(open("pipeline.json"))
    search = pipeline["searches"][0]
    model = search["model"]
    for profile in model["mass"] + [model["source"]]:
        name = profile.get("name")
        for key in list(profile):
            if key in ("type", "name"):
                continue
            if key == "centre":
                profile[key] = [truth[name + ".centre_x"], truth[name + ".centre_y"]]
            elif key == "mass_to_light" or (case == "ebpl" and name == "lens" and key == "einstein_radius"):
                # The one parameter left free (a search needs one), in a box too small to matter.
                t = truth[name + "." + key]
                profile[key] = {"uniform": [t * (1 - 1e-7), t * (1 + 1e-7)]}
            else:
                profile[key] = truth[name + "." + key]
    search["sampler"] = {"live_points": 10, "dlogz": 0.5}
    json.dump(pipeline, open("truth-pipeline.json", "w"))
    stellar = ["--stellar", "stars.json"] if case == "decomposed" else []
    subprocess.run([os.path.join(os.environ["SUBLENS_BIN"], "fit-smooth"), "data.fits", "--model", case,
                    "--source", "parametric", *stellar, "--pipeline", "truth-pipeline.json", "-q",
                    "-o", "truth-fit"], check=True)
    truth_log_likelihood = json.load(open("truth-fit/smooth.json"))["max_log_likelihood"]
    truth_excess = result["max_log_likelihood"] - truth_log_likelihood
    k = len(rows)
    # chi^2_k 99% quantile (Wilson-Hilferty; 33.4 for k = 17, exact 33.41).
    quantile = k * (1 - 2 / (9 * k) + 2.3263 * math.sqrt(2 / (9 * k))) ** 3
    print(f"  max ln L {result['max_log_likelihood']:.2f}, ln L at the truth {truth_log_likelihood:.2f} "
          f"(difference {truth_excess:+.2f}; ~{k / 2:.1f} expected, at most {quantile / 2:.1f} at 99%)", file=sys.stderr)
    if os.environ.get("INJECTION_CRITERION", "marginal") == "likelihood":
        # Only the fit's quality and the truth's likelihood decide; the marginal intervals are
        # reported (the decomposed posterior's mass lies along a ridge away from the truth).
        marginal = [f for f in failures if f in truth]
        failures = [f for f in failures if f not in truth]
        if marginal:
            print("  outside their marginal 99% intervals (reported, not failed): " + ", ".join(marginal), file=sys.stderr)
        if truth_excess > quantile / 2:
            failures.append(f"ln L at the truth {truth_excess:.2f} below the maximum (at most {quantile / 2:.1f})")
    # Either criterion: a maximum well below the truth's ln L is a sampler that never reached the
    # peak (k/2 + 5 sd of chi^2_k / 2 below, as dag_tiny bounds its truth gaps).
    floor = -(k / 2 + 5 * math.sqrt(k / 2))
    if truth_excess < floor:
        failures.append(f"max ln L {-truth_excess:.2f} below ln L at the truth (at most {-floor:.1f}): not converged")
sampler = json.load(open("fit/injection.json")).get("sampler", {})
user, system, wall = (float(v) for v in open("cpu.txt").read().split()[-3:])
searches = [{"search": s["search"], "calls": s["calls"], "wall_s": s["wall_s"]} for s in result.get("chain", [])]
line = {"name": f"injection/{case.replace('-', '_')}" + ("" if pixelised else "_parametric"),
        "chi2_per_pixel": chi2n, "chi2_band": band,
        "parameters": len(rows), "inside_99": sum(r["inside_99"] for r in rows),
        "calls": result["calls"], "wall_s": result.get("wall_s"), "fit_cpu_s": user + system, "fit_wall_s": wall,
        "live_points": sampler.get("live_points"), "slices": sampler.get("slices"),
        "method": sampler.get("method"),
        "log_evidence": result.get("log_evidence"), "log_evidence_error": result.get("log_evidence_error"),
        "clustering": os.environ.get("INJECTION_CLUSTERING", "0") == "1",
        "recovered": not failures, "table": rows}
ensemble = json.load(open("fit/injection.json")).get("ensemble")
if ensemble:
    line["ensemble"] = ensemble
if os.environ.get("INJECTION_TRUTH_DRAW"):
    line["truth_draw"] = int(os.environ["INJECTION_TRUTH_DRAW"])
    line["noise_seed"] = int(os.environ.get("INJECTION_NOISE_SEED", "4"))
if truth_excess is not None:
    line["max_log_likelihood"] = result["max_log_likelihood"]
    line["log_likelihood_at_truth"] = result["max_log_likelihood"] - truth_excess
    line["criterion"] = os.environ.get("INJECTION_CRITERION", "marginal")
if pixelised:
    pipeline = json.load(open("pipeline.json"))
    line["searches"] = searches
    line["source"] = {k: pipeline["searches"][1]["model"]["source"][k] for k in ("pixels", "interpolation")}
    line["source"]["magnification_mesh"] = pipeline["searches"][0]["model"]["source"]["mesh_shape"]
    # The brightness search ran at the true mass with the very mesh (same adapt image, same
    # KMeans centres) and coefficients the mass search then fixes, so its maximum ln L is the
    # mass search's ln L at the truth: max ln L - that, against ~ k/2 (k = 10 free parameters)
    # for an unbiased likelihood, tells a likelihood bias (large and positive) from a sampler
    # that missed the truth's region (negative).
    at_truth = json.load(open("fit/brightness.json"))
    truth_log_likelihood = at_truth["max_log_likelihood"]
    line["max_log_likelihood"] = result["max_log_likelihood"]
    line["log_likelihood_at_truth"] = truth_log_likelihood
    print(f"  max ln L {result['max_log_likelihood']:.2f}, ln L at the truth {truth_log_likelihood:.2f} "
          f"(difference {result['max_log_likelihood'] - truth_log_likelihood:+.2f}; ~{len(rows) / 2:.0f} expected)",
          file=sys.stderr)
    # Which part of ln Z = -(chi^2 + s^T H s + ln det(F+H) - ln det H + const)/2 the difference is
    # in: the data's (chi^2) or the source prior's (regularisation and the log determinants).
    # Measured at Table 1's size (noise seed 5): chi^2 10296.5 at the truth, 10295.9 at the
    # maximum, so the 29 nats are all in the prior's terms.
    line["chi_squared_at_truth"] = at_truth["fit"]["chi_squared"]
    line["chi_squared_at_maximum"] = result["fit"]["chi_squared"]
    gap = result["max_log_likelihood"] - truth_log_likelihood
    data_part = 0.5 * (at_truth["fit"]["chi_squared"] - result["fit"]["chi_squared"])
    print(f"  of the difference: {data_part:+.2f} from chi^2/2, {gap - data_part:+.2f} from the source prior's terms",
          file=sys.stderr)
    # Term by term (fit.evidence_terms, written since 2026-12-24): the gap's share of each, and
    # the terms' sum against the ln Z they make up.
    terms = [r["fit"].get("evidence_terms") for r in (at_truth, result)]
    if all(terms):
        for t in terms:
            total = -0.5 * (t["chi_squared"] + t["regularisation"] + t["log_det_curvature_regularisation"]
                            - t["log_det_regularisation"] + t["noise_normalisation"])
            if abs(total - t["log_evidence"]) > 1e-9 * abs(t["log_evidence"]):
                failures.append(f"evidence terms sum to {total:.6f}, not the ln Z {t['log_evidence']:.6f}")
        sign = {"chi_squared": -0.5, "regularisation": -0.5, "log_det_curvature_regularisation": -0.5,
                "log_det_regularisation": 0.5}
        share = {k: s * (terms[1][k] - terms[0][k]) for k, s in sign.items()}
        line["evidence_terms_at_truth"], line["evidence_terms_at_maximum"] = terms
        line["gap_by_term"] = share
        print("  the gap by term: " + ", ".join(f"{k} {v:+.2f}" for k, v in share.items()), file=sys.stderr)
print(f"  fit: {user + system:.1f} s CPU, {wall:.1f} s wall; " +
      ", ".join(f"{s['search']} {s['calls']} calls {s['wall_s']:.1f} s" for s in searches), file=sys.stderr)
print(json.dumps(line))
if failures:
    print("not recovered: " + ", ".join(failures), file=sys.stderr)
sys.exit(1 if failures and os.environ.get("INJECTION_CHECK") == "1" else 0)
PY
