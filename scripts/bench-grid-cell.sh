#!/usr/bin/env bash
# Per-cell wall time of the subhalo grid search (parametric source) on a Table 1 dataset:
# a smooth fit (fit-smooth, the parametric-ebpl pipeline with its live points scaled by
# SCALE: an under-converged but real smooth.json), then ONE grid cell at the default cell
# settings (50 live points, 5 slices, --threads 1), written to OUT as
# "sublens/grid-cell-timing" with the machine's load average (the cores may be shared).
# Usage: scripts/bench-grid-cell.sh DATASET CELL WORKDIR OUT [SCALE]
set -euo pipefail
dataset="$1" cell="$2" work="$3" out="$4" scale="${5:-0.05}"
bin="$(cd "$(dirname "$0")/.." && pwd)/bin"
py="${PYTHON:-/usr/bin/python3}"
mkdir -p "$work"
load_before="$(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s.%N)
"$bin/fit-smooth" "$dataset" --model ebpl --source parametric --live-points-scale "$scale" --threads 1 -q -o "$work/fit"
mid=$(date +%s.%N)
"$bin/grid-search" "$dataset" "$work/fit/smooth.json" --cell "$cell" --live-points 50 --slices 5 --threads 1 -q -o "$work/grid"
end=$(date +%s.%N)
load_after="$(cut -d' ' -f1-3 /proc/loadavg)"
"$py" - "$dataset" "$cell" "$work" "$out" "$scale" "$start" "$mid" "$end" "$load_before" "$load_after" "$(nproc)" <<'PY'
import json, sys, hashlib
dataset, cell, work, out, scale, t0, t1, t2, lb, la, ncpu = sys.argv[1:]
smooth = json.load(open(f"{work}/fit/smooth.json"))
c = json.load(open(f"{work}/grid/cells/{cell}.json"))
doc = {
  "schema": "sublens/grid-cell-timing", "version": 1,
  "description": "Wall time of one subhalo grid cell (parametric source, eBPL + shear + cored Sersic + NFW subhalo) at the default cell settings, measured with scripts/bench-grid-cell.sh.",
  "dataset": {"path": dataset, "sha256": hashlib.sha256(open(dataset, "rb").read()).hexdigest()},
  "smooth_fit": {"pipeline": smooth["pipeline"]["file"], "live_points_scale": float(scale),
                 "note": "a real fit-smooth run with every search's live points scaled down (under-converged), so the cell's priors are wider than a converged fit would pass",
                 "chain": smooth["chain"], "wall_s": float(t1) - float(t0),
                 "chi_squared_per_pixel": smooth["fit"]["chi_squared_per_pixel"]},
  "cell": {"index": int(cell), "live_points": c["sampler"]["live_points"], "slices": c["sampler"]["slices"],
           "method": c["sampler"]["method"], "threads": c["sampler"]["threads"],
           "free_parameters": len(c["parameters"]), "calls": c["calls"], "wall_s": c["wall_s"],
           "process_wall_s": float(t2) - float(t1),
           "ms_per_call": 1000.0 * c["wall_s"] / c["calls"], "likelihood": c["likelihood"],
           "max_log_likelihood": c["max_log_likelihood"], "log_evidence": c["log_evidence"]},
  "machine": {"cpus": int(ncpu), "loadavg_before": lb, "loadavg_after": la,
              "note": "2 cores shared with other jobs: times are upper bounds for an idle core"},
}
json.dump(doc, open(out, "w"), indent=1)
print(json.dumps(doc["cell"]))
PY
