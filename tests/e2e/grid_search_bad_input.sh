#!/usr/bin/env bash
# grid-search and refine refuse bad input before writing anything: a smooth result of another
# schema or from another dataset (sha256), cells outside the image, a grid with no cells, a
# cell index out of range, a --with-subhalo file that is not a refine result or a skipped
# refine, a grid.json from another dataset, a mask radius that leaves no pixel, a negative
# --cell or --seed, --collect without the grid folder, -o naming a file or "-". Each: one error
# line naming the file or option and what was expected, a non-zero exit, no output folder.
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 5 -q -o data.fits --truth truth.json \
  || fail "simulate"
"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 6 -q -o other.fits --truth other.json \
  || fail "simulate other"
"$bin/fit-smooth" data.fits --pipeline "$ref/pipeline.json" --live-points-scale 0.4 --threads 1 -q -o fit \
  || fail "fit-smooth"

source "$SUBLENS_ROOT/tests/e2e/helpers/expect_tool_error.sh"
expect_error() { expect_tool_error "$@"; }  # NAME PATTERN TOOL ARGS...
cells=(--cells-per-side 2 --half-extent 1.0 --live-points 4 --baseline-live-points 4)
expect_error schema 'truth.json\[schema\].*sublens/result' grid-search data.fits truth.json "${cells[@]}"
expect_error dataset 'fit/smooth.json\[dataset.sha256\].*another dataset' grid-search other.fits fit/smooth.json "${cells[@]}"
expect_error outside 'outside the image.*2.5.*at most the image half-size 2' grid-search data.fits fit/smooth.json \
  --cells-per-side 2 --half-extent 2.5
expect_error zero 'no cells.*0 per side' grid-search data.fits fit/smooth.json --cells-per-side 0 --half-extent 1
expect_error cell 'cell index out of range.*0 to 3' grid-search data.fits fit/smooth.json "${cells[@]}" --cell 4
expect_error with-schema 'fit/smooth.json\[schema\].*sublens/refine' grid-search data.fits fit/smooth.json "${cells[@]}" \
  --with-subhalo fit/smooth.json
echo '{"schema": "sublens/refine", "version": 1, "skipped": true, "reason": "the grid'"'"'s max Delta L 1.2 is not above 5"}' > skipped.json
expect_error with-skipped 'skipped.json\[skipped\].*no first subhalo' grid-search data.fits fit/smooth.json "${cells[@]}" \
  --with-subhalo skipped.json
cat > foreign-grid.json <<'JSON'
{"schema": "sublens/grid", "version": 1, "dataset": {"path": "x.fits", "sha256": "0000000000000000000000000000000000000000000000000000000000000000"},
 "max": {"delta_log_likelihood": 20.0, "best": {"x": 0.5, "y": 0.5, "log10_m200": 9.0}}}
JSON
expect_error refine-dataset 'foreign-grid.json\[dataset.sha256\].*another dataset' refine data.fits foreign-grid.json
"${PYTHON:-/usr/bin/python3}" -c '
import json; smooth = json.load(open("fit/smooth.json"))
cell = {"delta_log_likelihood": 1.0, "best": {"x": 0.5, "y": 0.5, "log10_m200": 9.0}}
json.dump({"schema": "sublens/grid", "version": 1, "dataset": smooth["dataset"], "max": cell, "cells": [cell] * 4},
          open("four-cells.json", "w"))' || fail "four-cells.json"
expect_error refine-from-cell 'four-cells.json\[cells\].*no such cell.*got 4.*below 4' refine data.fits four-cells.json --from-cell 4
expect_error refine-schema 'fit/smooth.json\[schema\].*sublens/grid' refine data.fits fit/smooth.json
# A mask radius that leaves no pixel, in the smooth result grid-search reads or the grid.json
# refine reads: named there, before any output.
"${PYTHON:-/usr/bin/python3}" -c '
import json
smooth = json.load(open("fit/smooth.json"))
smooth["likelihood"]["mask_radius"] = 0.001
json.dump(smooth, open("tiny-mask-smooth.json", "w"))
grid = json.load(open("four-cells.json"))
grid["likelihood"] = {"mask_radius": 0.001, "sub_grid": 1}
grid["max"]["index"] = 0
json.dump(grid, open("tiny-mask-grid.json", "w"))' || fail "tiny-mask inputs"
expect_error mask 'tiny-mask-smooth.json\[likelihood.mask_radius\]: the mask leaves no pixel of data.fits' \
  grid-search data.fits tiny-mask-smooth.json "${cells[@]}"
expect_error refine-mask 'tiny-mask-grid.json\[likelihood.mask_radius\]: the mask leaves no pixel of data.fits' \
  refine data.fits tiny-mask-grid.json --macro-priors smooth
# Negative indices and seeds are refused (not run as the whole grid, not wrapped round), and
# --collect wants the grid's folder (no empty folder made).
expect_error negative-cell '\--cell: got -1; expected a non-negative integer' grid-search data.fits fit/smooth.json \
  "${cells[@]}" --cell -1
expect_error negative-seed '\--seed: got -1; expected a non-negative integer' grid-search data.fits fit/smooth.json \
  "${cells[@]}" --baseline --seed -1
expect_error collect-missing 'out-collect-missing: no grid folder to collect' grid-search data.fits fit/smooth.json \
  "${cells[@]}" --collect
# The folder tools' -o: an existing file or '-' is one error line, and nothing is written.
: > afile
for tool_args in "grid-search data.fits fit/smooth.json ${cells[*]} --baseline" "fit-smooth data.fits --pipeline $ref/pipeline.json" \
    "refine data.fits tiny-mask-grid.json --macro-priors smooth --only-if-above 1e9"; do
  read -r -a argv <<<"$tool_args"
  if "$bin/${argv[0]}" "${argv[@]:1}" -q -o afile 2> err-afile.txt; then fail "${argv[0]} -o afile: accepted"; fi
  grep -qF "${argv[0]}: afile: exists and is not a folder" err-afile.txt || fail "${argv[0]} -o afile: $(cat err-afile.txt)"
  [[ -f afile && ! -s afile ]] || fail "${argv[0]} wrote into afile"
  if "$bin/${argv[0]}" "${argv[@]:1}" -q -o - > out-dash.txt 2> err-dash.txt; then fail "${argv[0]} -o -: accepted"; fi
  grep -qF "${argv[0]}: [-o]: this tool writes a folder of files, not a stream" err-dash.txt ||
    fail "${argv[0]} -o -: $(cat err-dash.txt)"
  [[ ! -e ./- && ! -s out-dash.txt ]] || fail "${argv[0]} -o - wrote something"
done
exit 0
