#!/usr/bin/env bash
# fit-smooth restores a finished chain from its result JSONs alone (a fresh clone's committed
# results/ hold no FITS): every reused search whose fit file is missing gets it back from its
# maximum-likelihood point under its own provenance, byte for byte, so the next search's
# adapt image (the previous search's model image) has the checksum its result recorded and
# that search is reused too instead of rerun. A short pixelised chain of
# tests/e2e/helpers/short-pixelised-chain.sh (magnification mesh, KMeans brightness mesh with adaptive
# regularisation on the first one's adapt image, then the eBPL + shear search on the second's):
# both adapt-image hand-overs are exercised. ~30 s CPU.
set -uo pipefail
bin="$SUBLENS_BIN"
fail() { echo "FAIL: $*" >&2; exit 1; }

bash "$SUBLENS_ROOT/tests/e2e/helpers/short-pixelised-chain.sh" "$PWD/chain" || exit 1
cd chain || fail "no chain folder"
searches=$(ls fit/*.fit.fits 2>/dev/null | xargs -n1 basename | sed 's/\.fit\.fits$//')
[[ $(wc -w <<<"$searches") -ge 3 ]] || fail "the chain wrote fewer than 3 searches: $searches"
grep -q '"adapt_image"' fit/smooth.json || fail "the chain's last search has no adapt image: nothing to test"

mkdir -p restored
cp fit/*.json restored/
rm -f restored/smooth.json
"$bin/fit-smooth" data.fits --model ebpl --source pixelised --pipeline pipeline.json --seed 1 -o restored \
  2> restored.err || { cat restored.err; fail "fit-smooth over the result JSONs"; }
ls restored/*.samples.fits > /dev/null 2>&1 && { cat restored.err; fail "a search was rerun (it wrote samples)"; }
for s in $searches; do
  grep -q "^$s: remade its missing fit file from the maximum-likelihood point (ln L .*, as recorded)" restored.err ||
    { cat restored.err; fail "$s: its fit file was not remade, or not as recorded"; }
  cmp -s "fit/$s.fit.fits" "restored/$s.fit.fits" || fail "$s.fit.fits remade differs from the one first written"
done
"$bin/compare" restored/smooth.json fit/smooth.json > compare.txt 2>&1 || { cat compare.txt; fail "smooth.json differs"; }
[[ -z "$(ls restored | grep '\.tmp$')" ]] || fail "temporary files left"

# A remade image that differs (here: another noise realisation, so another dataset) is not
# silently taken as the chain's: the dataset's checksum already refuses the reuse.
"$bin/simulate" --lens lens.json --settings settings.json --seed 99 -q -o other.fits --truth other-truth.json ||
  fail "simulate another realisation"
mkdir -p other && cp fit/*.json other/ && rm -f other/smooth.json
"$bin/fit-smooth" other.fits --model ebpl --source pixelised --pipeline pipeline.json --seed 1 --stop-after \
  "$(head -1 <<<"$searches")" -o other 2> other.err || { cat other.err; fail "fit-smooth on another dataset"; }
grep -q "remade its missing fit file" other.err && fail "a search of another dataset was reused"
echo "restore: ok ($(wc -w <<<"$searches") searches remade byte for byte)"
