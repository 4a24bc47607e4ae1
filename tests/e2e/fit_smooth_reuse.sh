#!/usr/bin/env bash
# fit-smooth --reuse-from (the DAG's four chains of a dataset share their first search): a
# finished search with the same model, dataset, likelihood, sampler settings and seed is copied
# from the other folder (result, samples, images) instead of rerun, and gives the same result;
# another seed is rerun. Small configuration of tests/reference/grid.
set -uo pipefail
bin="$SUBLENS_BIN"
ref="$SUBLENS_ROOT/tests/reference/grid"
fail() { echo "FAIL: $*" >&2; exit 1; }

"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 4 -q -o data.fits --truth truth.json \
  || fail "simulate"
"$bin/fit-smooth" data.fits --pipeline "$ref/pipeline.json" -q -o first || fail "fit-smooth"
search="$(ls first/*.samples.fits | head -1)"; search="$(basename "$search" .samples.fits)"
[[ -n "$search" ]] || fail "no search result in first/"
"$bin/fit-smooth" data.fits --pipeline "$ref/pipeline.json" --reuse-from first -o second 2> second.err \
  || { cat second.err; fail "fit-smooth --reuse-from"; }
grep -q "$search: reused the finished search in first" second.err || { cat second.err; fail "not reused"; }
for suffix in .json .samples.fits .fit.fits; do
  cmp -s "first/$search$suffix" "second/$search$suffix" || fail "$search$suffix differs from the reused one"
done
"$bin/compare" first/smooth.json second/smooth.json > compare.txt 2>&1 || { cat compare.txt; fail "smooth.json differs"; }
"$bin/fit-smooth" data.fits --pipeline "$ref/pipeline.json" --reuse-from first --seed 2 -o third 2> third.err \
  || { cat third.err; fail "fit-smooth --seed 2"; }
if grep -q "reused" third.err; then fail "a search of another seed was reused"; fi
[[ -z "$(ls third | grep '\.tmp$')" ]] || fail "temporary files left"
# The same dataset made again by another command line (so another file: the header records it)
# is the same dataset: its searches are reused (results key datasets by content).
"$bin/simulate" --lens "$ref/lens.json" --settings "$ref/settings.json" --seed 4 --threads 2 -o again.fits \
  --truth truth-again.json 2>/dev/null || fail "simulate again"
cmp -s data.fits again.fits && fail "the second simulate wrote the very same file: the test proves nothing"
"$bin/fit-smooth" again.fits --pipeline "$ref/pipeline.json" --reuse-from first -o fourth 2> fourth.err \
  || { cat fourth.err; fail "fit-smooth on the rewritten dataset"; }
grep -q "$search: reused the finished search in first" fourth.err || { cat fourth.err; fail "the rewritten dataset's search was not reused"; }
echo "reuse: ok ($search)"
