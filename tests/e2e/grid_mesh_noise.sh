#!/usr/bin/env bash
# grid-search --mesh-noise: a collected pixelised grid's maxima evaluated again on other KMeans
# brightness meshes. On the short pixelised chain of tests/e2e/helpers/short-pixelised-chain.sh
# and a 2 x 2 optimised grid: the grid's own mesh gives back every
# collected maximum; other seeds give other meshes (the baseline's ln L moves) and the same
# seeds the same numbers; the summaries agree with the per-seed values. ~1 min CPU.
set -uo pipefail
bin="$SUBLENS_BIN"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }

bash "$SUBLENS_ROOT/tests/e2e/helpers/short-pixelised-chain.sh" "$PWD/chain" || exit 1
cd chain || fail "no chain folder"
grep -q '"mesh": "brightness"' fit/smooth.json || fail "the chain's fit has no brightness mesh: nothing to test"
grid=(--cells-per-side 2 --half-extent 0.8 --cell-search optimise --polish-method bobyqa --polish-calls 60
      --optimise-screen-draws 4 --optimise-polish-starts 1 --repolish-cells 1 --repolish-above -1e300 -q)
"$bin/grid-search" data.fits fit/smooth.json "${grid[@]}" -o grid || fail "grid-search"
"$bin/grid-search" data.fits fit/smooth.json "${grid[@]}" --mesh-noise 3 -o grid || fail "grid-search --mesh-noise"
cp grid/mesh_noise.json first.json
"$bin/grid-search" data.fits fit/smooth.json "${grid[@]}" --mesh-noise 3 -o grid || fail "grid-search --mesh-noise again"
"$py" - grid/grid.json first.json grid/mesh_noise.json <<'PY' || fail "mesh_noise.json"
import json, math, statistics, sys
grid, first, again = (json.load(open(f)) for f in sys.argv[1:])
assert again["schema"] == "sublens/mesh-noise" and again["seeds"] == 3, again["schema"]
# The grid's own mesh: every collected maximum back (same code, same adapt image).
assert again["own_mesh_max_abs_difference"] <= 1e-6, again["own_mesh_max_abs_difference"]
for cell, entry in zip(grid["cells"], again["cells"]):
    own = entry["own_mesh_delta_log_likelihood"]
    assert abs(own - cell["delta_log_likelihood"]) <= 1e-6, (own, cell["delta_log_likelihood"])
# Other seeds, other meshes: the baseline's ln L is not the same on all of them.
seeds = [row["kmeans_seed"] for row in again["per_seed"]]
assert seeds == [1, 2, 3], seeds
base = [row["baseline_log_likelihood"] for row in again["per_seed"]]
assert len(set(base)) == 3 and all(b != again["baseline"]["own_mesh_log_likelihood"] for b in base), base
# The same seeds give the same numbers.
assert first["per_seed"] == again["per_seed"] and first["cells"] == again["cells"]
# The summaries are those of the per-seed values.
for k, entry in enumerate(again["cells"]):
    values = [row["delta_log_likelihood"][k] for row in again["per_seed"]]
    assert abs(entry["mean"] - statistics.mean(values)) < 1e-9 and abs(entry["sd"] - statistics.stdev(values)) < 1e-9
    assert entry["fraction_above_5"] == sum(v > 5 for v in values) / 3
maxima = [row["max_delta_log_likelihood"] for row in again["per_seed"]]
assert all(m == max(row["delta_log_likelihood"]) for m, row in zip(maxima, again["per_seed"]))
assert abs(again["max"]["grid_max_other_meshes"]["mean"] - statistics.mean(maxima)) < 1e-9
assert again["max"]["recorded_cell"] == grid["max"]["cell"]
print("own mesh", grid["max"]["delta_log_likelihood"], "other meshes", maxima, "baseline", base)
PY
echo "mesh noise: ok"
