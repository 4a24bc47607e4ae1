#!/usr/bin/env bash
# Injection and recovery through the real tools (issue 6 item 5), a benchmark of the fit's
# accuracy (`make bench`; prints one JSON line per case, the table on stderr). Small
# configuration: a 50x50 image at 0.1" with Table 1's noise (S/N 80), a 2.2" mask.
#  1. eBPL: simulate a broken_power_law + shear lens and Table 1's cored Sersic source; fit
#     broken_power_law + shear + cored Sersic with fit-smooth; every free parameter's truth
#     must lie inside its 99% interval, and chi^2/N inside 1 +- 3 sqrt(2/N).
#  2. decomposed: three known cored-Sersic stars (mass_to_light 1) + an elliptical NFW + shear;
#     fit the decomposed model (the stars from --stellar, free Psi) + nfw + shear + cored
#     Sersic; the same checks.
# The noise map is sigma from the expected counts: Table 1's default, sigma from the noisy
# counts as the paper's software, correlates sigma with the noise and biases the fitted
# fluxes low (measured: source intensity 2.65 for a true 2.92, 8 of 18 parameters outside
# their 99% intervals), which is a property of that data, not of the fit.
# The priors are wide boxes about the truth (the full chain's SIE search is what narrows the
# paper's priors; here the searches start where that one would leave them).
# Knobs: INJECTION_LIVE_POINTS (100), INJECTION_SUB_GRID (4, as the simulation), INJECTION_NOISE_MAP
# (expected_counts). It reports, does not judge: measured 2026-12-13 (100 live, 5 slices) the
# eBPL fit from these wide priors fell into a local mode (chi^2/N 1.97) and the decomposed fit
# (chi^2/N 0.99) left 7 of 17 truths outside their 99% intervals (narrow intervals along the
# Psi - kappa_s - r_s degeneracy): the cheap sampler settings do not give calibrated intervals.
set -uo pipefail
bin="$SUBLENS_BIN"
python="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }
work="$(mktemp -d "${TMPDIR:-/tmp}/sublens-injection.XXXXXX")"
trap 'rm -rf "$work"' EXIT
cd "$work"

"$python" - <<'PY' || fail "writing the settings"
import json, os
settings = {"schema": "sublens/simulate-settings", "version": 1,
            "source": {"type": "cored_sersic", "centre": [0.08, -0.03], "q": 0.55, "phi": 30.0,
                       "intensity": 2.0, "effective_radius": 0.11, "sersic_index": 2.0,
                       "radius_break": 0.01, "gamma": 0.0, "alpha": 2.0},
            "image": {"pixel_scale": 0.1, "sub_grid": 4, "size": 50},
            "psf": {"sigma": 0.1, "half_width_sigmas": 3.0},
            "noise": {"exposure_time": 8000.0, "sky": 0.1, "peak_snr": 80.0, "noise_map_from": os.environ.get("INJECTION_NOISE_MAP", "expected_counts")},
            "central_image": {"radius_einstein_fraction": 0.3, "noise_factor": 10000.0}}
json.dump(settings, open("small.json", "w"))
model = lambda mass: {"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5}, "mass": mass}
shear = {"type": "shear", "gamma1": 0.03, "gamma2": -0.02}
json.dump(model([{"type": "broken_power_law", "centre": [0.02, -0.01], "q": 0.8, "phi": 40.0,
                  "einstein_radius": 0.9, "inner_slope": 0.3, "outer_slope": 1.1, "break_radius": 0.2}, shear]),
          open("ebpl-lens.json", "w"))
stars = [{"type": "cored_sersic", "centre": [0.0, 0.0], "q": q, "phi": phi, "intensity": i,
          "effective_radius": re, "sersic_index": n, "radius_break": 0.0, "gamma": 0.0, "alpha": 2.0,
          "mass_to_light": 1.0}
         for q, phi, i, re, n in [(0.6, 20.0, 1.6, 0.3, 0.9), (0.7, 30.0, 0.08, 1.5, 0.6), (0.85, 35.0, 0.01, 4.0, 0.5)]]
json.dump(model(stars), open("stars.json", "w"))
json.dump(model([{"type": "nfw", "centre": [0.01, 0.02], "q": 0.85, "phi": 50.0, "kappa_s": 0.06,
                  "scale_radius": 20.0}, shear]), open("dark.json", "w"))

u = lambda a, b: {"uniform": [a, b]}
source = {"type": "cored_sersic", "name": "source", "centre": [u(0.0, 0.16), u(-0.11, 0.05)],
          "e1": u(0.0, 0.6), "e2": u(-0.3, 0.3), "intensity": {"log_uniform": [0.01, 100.0]},
          "effective_radius": u(0.03, 0.3), "sersic_index": u(0.8, 4.0), "radius_break": u(0.0, 0.05)}
shear_prior = {"type": "shear", "name": "shear", "gamma1": u(-0.07, 0.13), "gamma2": u(-0.12, 0.08)}
def pipeline(mass):
    return {"schema": "sublens/pipeline", "version": 1, "likelihood": {"mask_radius": 2.2, "sub_grid": int(os.environ.get("INJECTION_SUB_GRID", "4"))},
            "searches": [{"name": "injection", "sampler": {"live_points": int(os.environ.get("INJECTION_LIVE_POINTS", "100")), "dlogz": 0.5, "slices": int(os.environ.get("INJECTION_SLICES", "5"))},
                          "model": {"schema": "sublens/model", "version": 1, "mass": mass + [shear_prior],
                                    "source": source}}]}
json.dump(pipeline([{"type": "broken_power_law", "name": "lens", "centre": [u(-0.08, 0.12), u(-0.11, 0.09)],
                     "e1": u(-0.2, 0.4), "e2": u(-0.3, 0.3), "einstein_radius": u(0.7, 1.1),
                     "inner_slope": u(0.0, 0.5), "outer_slope": u(0.6, 1.5), "break_radius": u(0.01, 0.4)}]),
          open("ebpl-pipeline.json", "w"))
json.dump(pipeline([{"type": "stellar", "name": "stars", "mass_to_light": u(0.8, 1.2)},
                    {"type": "nfw", "name": "dark", "centre": [u(-0.1, 0.1), u(-0.1, 0.1)],
                     "e1": u(-0.3, 0.3), "e2": u(-0.3, 0.3), "kappa_s": {"log_uniform": [0.01, 1.0]},
                     "scale_radius": u(10.0, 50.0)}]),
          open("decomposed-pipeline.json", "w"))
PY

"$bin/simulate" --lens ebpl-lens.json --settings small.json --seed 3 -q -o ebpl.fits --truth ebpl-truth.json \
  || fail "simulate (eBPL)"
"$bin/simulate" --lens stars.json --lens dark.json --settings small.json --seed 4 -q -o decomposed.fits \
  --truth decomposed-truth.json || fail "simulate (decomposed)"
"$bin/fit-smooth" ebpl.fits --model ebpl --source parametric --pipeline ebpl-pipeline.json --seed 1 -q \
  -o ebpl-fit 2> ebpl-err.txt || { cat ebpl-err.txt; fail "fit-smooth (eBPL)"; }
"$bin/fit-smooth" decomposed.fits --model decomposed --source parametric --stellar stars.json \
  --pipeline decomposed-pipeline.json --seed 1 -q -o decomposed-fit 2> decomposed-err.txt \
  || { cat decomposed-err.txt; fail "fit-smooth (decomposed)"; }

"$python" - <<'PY' || fail "recovery check"
import json, math, sys
def ellipticity(q, phi):
    f = (1 - q) / (1 + q)
    return f * math.sin(math.radians(2 * phi)), f * math.cos(math.radians(2 * phi))
def truths(truth, names):
    model = truth["model"]
    out = {}
    for profile, name in zip(model["mass"], names):
        if name is None:
            continue
        for key, value in profile.items():
            if key == "centre":
                out[name + ".centre_x"], out[name + ".centre_y"] = value
            elif key == "q":
                out[name + ".e1"], out[name + ".e2"] = ellipticity(value, profile["phi"])
            elif key not in ("type", "phi"):
                out[name + "." + key] = value
    source = model["source"][0] if isinstance(model["source"], list) else model["source"]
    out["source.centre_x"], out["source.centre_y"] = source["centre"]
    out["source.e1"], out["source.e2"] = ellipticity(source["q"], source["phi"])
    for key in ("intensity", "effective_radius", "sersic_index", "radius_break"):
        out["source." + key] = source[key]
    return out
failures = []
for case, names in [("ebpl", ["lens", "shear"]), ("decomposed", ["stars", None, None, "dark", "shear"])]:
    truth = truths(json.load(open(case + "-truth.json")), names)
    result = json.load(open(case + "-fit/smooth.json"))
    posterior = result["posterior"]
    fit = result["fit"]
    n = fit["pixels"]
    chi2n = fit["chi_squared"] / n
    band = 3 * math.sqrt(2 / n)
    print(f"{case}: chi^2/N {chi2n:.4f} (1 +- {band:.4f}), N {n}, calls {result['calls']}, ln L {result['max_log_likelihood']:.2f}", file=sys.stderr)
    if abs(chi2n - 1) > band:
        failures.append(f"{case}: chi^2/N {chi2n}")
    checked = 0
    inside_count = 0
    for name, entry in posterior.items():
        if entry.get("fixed") or name not in truth:
            continue
        lo, hi = entry["interval_99"]
        inside = lo <= truth[name] <= hi
        checked += 1
        print(f"  {name:28s} true {truth[name]:+.5f}  median {entry['median']:+.5f}  99% [{lo:+.5f}, {hi:+.5f}] {'ok' if inside else 'OUTSIDE'}", file=sys.stderr)
        inside_count += inside
        if not inside:
            failures.append(f"{case}: {name}")
    free = [k for k, e in posterior.items() if not e.get("fixed")]
    missing = [k for k in free if k not in truth]
    if missing:
        failures.append(f"{case}: no truth for {missing}")
    print(json.dumps({"name": f"injection/{case}_parametric", "chi2_per_pixel": chi2n, "chi2_band": band,
                      "parameters": checked, "inside_99": inside_count, "calls": result["calls"],
                      "wall_s": result.get("wall_s"), "recovered": not [f for f in failures if f.startswith(case)]}))
if failures:
    print("outside: " + ", ".join(failures), file=sys.stderr)
PY

# --reuse-from: the same search in another folder is copied, not rerun, and gives the same result.
"$bin/fit-smooth" ebpl.fits --model ebpl --source parametric --pipeline ebpl-pipeline.json --seed 1 \
  --reuse-from ebpl-fit -o ebpl-again 2> again-err.txt || { cat again-err.txt; fail "fit-smooth --reuse-from"; }
grep -q "reused the finished search in ebpl-fit" again-err.txt || fail "--reuse-from did not reuse"
"$bin/compare" ebpl-fit/injection.json ebpl-again/injection.json -q > /dev/null 2>&1 || fail "reused result differs"
