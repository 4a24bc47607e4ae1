#!/usr/bin/env bash
# "polish_calls" (pipeline sampler setting; grid-search/refine --polish-calls): after sampling,
# Nelder-Mead from the best point. The result's max ln L is then the polished one, never below
# the sampler's, and the best-fit images are made at the polished point (their ln L equals it).
# Small configuration of tests/reference/grid with few live points, where the sampler's best
# is visibly short of the maximum.
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 4 -q -o data.fits --truth truth.json \
  || fail "simulate"
"$py" - "$ref/pipeline.json" <<'PY' || fail "pipeline copy"
import json, sys
p = json.load(open(sys.argv[1]))
for s in p["searches"]:
    s["sampler"]["live_points"] = 8
    s["sampler"]["polish_calls"] = 1500
json.dump(p, open("polish.json", "w"))
PY
"$bin/fit-smooth" data.fits --pipeline polish.json -q -o fit || fail "fit-smooth with polish"
"$py" - <<'PY' || fail "polish result"
import glob, json
results = [json.load(open(f)) for f in glob.glob("fit/*.json") if not f.endswith("/smooth.json")] or [json.load(open("fit/smooth.json"))]
for r in results:
    p = r["polish"]
    print(r["search"], "sampler", p["sampler_max_log_likelihood"], "polished", p["max_log_likelihood"], "calls", p["calls"])
    assert p["calls"] > 0 and p["calls"] <= 1500 + 50, p
    assert p["max_log_likelihood"] >= p["sampler_max_log_likelihood"], p
    assert abs(r["max_log_likelihood"] - p["max_log_likelihood"]) < 1e-9, (r["max_log_likelihood"], p)
    assert abs(r["fit"]["log_likelihood"] - r["max_log_likelihood"]) < 1e-6 * abs(r["max_log_likelihood"]), r["fit"]
    assert p["improvement"] > 0.01, "8 live points should leave room to improve: " + str(p)
PY
# A different polish budget is a different search: not reused.
sed 's/"polish_calls": 1500/"polish_calls": 200/' polish.json > polish200.json
"$bin/fit-smooth" data.fits --pipeline polish200.json -q -o fit || fail "rerun"
"$py" -c '
import json; r = json.load(open("fit/smooth.json"))
assert r["sampler"]["requested_polish_calls"] == 200 and r["polish"]["calls"] <= 250, r["polish"]' \
  || fail "a search with another polish budget was reused"
echo "polish: ok"
