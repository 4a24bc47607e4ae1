#!/usr/bin/env bash
# scripts/copy-small-outputs.py copies a results folder's small outputs (JSON, step times, PNG,
# Markdown, LaTeX) with their layout, never FITS, checkpoints or temporary files; --newer keeps
# files at or before the reference file's time out, --exclude skips a folder, and a second copy
# finds everything the same; --also PATTERN takes matching files too (a run's checkpoints), and
# --gzip PATTERN takes them gzipped.
set -uo pipefail
py="${PYTHON:-/usr/bin/python3}"
script="$SUBLENS_ROOT/scripts/copy-small-outputs.py"
fail() { echo "FAIL: $*" >&2; exit 1; }

mkdir -p src/p1/smooth/fit src/quick src/figures
for f in p1/smooth/fit/grid.json p1/smooth/fit/grid.json.time figures/fig1.png claims.md claims.tex \
         quick/claims.json p1/smooth/fit/dataset.fits p1/smooth/fit/cells.checkpoint p1/smooth/fit/.grid.json.tmp \
         p1/smooth/fit/.grid.json.time.tmp .tmp.claims.json; do
  echo "$f" > "src/$f"
done
touch -d '2 days ago' src/claims.md
touch -d '1 day ago' start
"$py" "$script" src dst --newer start --exclude quick -n > listed.txt 2> log || { cat log; fail "copy -n"; }
[[ ! -e dst ]] || fail "-n wrote files"
grep -q "4 to copy" log || fail "-n summary: $(cat log)"
[[ $(wc -l < listed.txt) == 4 ]] || fail "-n listed $(cat listed.txt)"
"$py" "$script" src dst --newer start --exclude quick 2> log || { cat log; fail "copy"; }
got="$(cd dst && find . -type f | LC_ALL=C sort | tr '\n' ' ')"
want="./claims.tex ./figures/fig1.png ./p1/smooth/fit/grid.json ./p1/smooth/fit/grid.json.time "
[[ "$got" == "$want" ]] || fail "copied '$got', expected '$want'"
cmp -s src/p1/smooth/fit/grid.json dst/p1/smooth/fit/grid.json || fail "content differs"
grep -q "4 copied, 0 already the same" log || fail "summary: $(cat log)"
"$py" "$script" src dst --newer start --exclude quick 2> log2 || fail "second copy"
grep -q "0 copied, 4 already the same (0 of them retimed" log2 || fail "second summary: $(cat log2)"
# A step that reran and wrote the same bytes: the copy takes its new time, content untouched.
touch -d '1 hour ago' src/p1/smooth/fit/grid.json
"$py" "$script" src dst --newer start --exclude quick 2> log3 || fail "third copy"
grep -q "0 copied, 4 already the same (1 of them retimed" log3 || fail "third summary: $(cat log3)"
[[ $(stat -c %Y src/p1/smooth/fit/grid.json) == $(stat -c %Y dst/p1/smooth/fit/grid.json) ]] \
  || fail "the same file kept its old time"
# --also: the checkpoint comes too (not the dataset, nor the temporary files).
# A hidden file comes only when a pattern names it (timed.sh's .TARGET.time.partial).
echo "12.5 20.1" > src/p1/smooth/fit/.refine.json.time.partial
"$py" "$script" src dst-also --newer start --exclude quick --also '*.checkpoint' --also '.*.time.partial' 2> log4 || fail "copy --also"
got="$(cd dst-also && find . -type f | LC_ALL=C sort | tr '\n' ' ')"
want="./claims.tex ./figures/fig1.png ./p1/smooth/fit/.refine.json.time.partial ./p1/smooth/fit/cells.checkpoint ./p1/smooth/fit/grid.json ./p1/smooth/fit/grid.json.time "
[[ "$got" == "$want" ]] || fail "--also copied '$got', expected '$want'"
# --gzip: the dataset comes gzipped as dataset.fits.gz, the same bytes packed; a second copy finds it the same.
"$py" "$script" src dst-gzip --newer start --exclude quick --gzip '*.fits' 2> log5 || fail "copy --gzip"
[[ -f dst-gzip/p1/smooth/fit/dataset.fits.gz && ! -e dst-gzip/p1/smooth/fit/dataset.fits ]] || fail "--gzip did not write dataset.fits.gz"
cmp -s <(gzip -dc dst-gzip/p1/smooth/fit/dataset.fits.gz) src/p1/smooth/fit/dataset.fits || fail "--gzip packed other bytes"
grep -q "5 copied" log5 || fail "--gzip summary: $(cat log5)"
"$py" "$script" src dst-gzip --newer start --exclude quick --gzip '*.fits' 2> log6 || fail "second copy --gzip"
grep -q "0 copied, 5 already the same" log6 || fail "second --gzip summary: $(cat log6)"
if "$py" "$script" missing dst 2> err; then fail "a missing source was accepted"; fi
grep -q "missing: not a folder" err || fail "message: $(cat err)"
if "$py" "$script" src src/inside 2> err; then fail "a destination inside the source was accepted"; fi
grep -q "src/inside: inside src" err || fail "message: $(cat err)"
echo "copy_small_outputs: ok"
