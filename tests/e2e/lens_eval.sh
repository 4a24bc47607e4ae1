#!/usr/bin/env bash
# lens-eval: an SIS (sie with q = 1) against its closed form, stdin and --points input, the
# header line, and bad input (q > 1, unknown type, a bad points line): one line naming the
# file and key, non-zero exit, no output file.
set -uo pipefail
bin="$SUBLENS_BIN"
python="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }

cat > sis.json <<'JSON'
{"schema": "sublens/model", "version": 1, "redshifts": {"lens": 0.2, "source": 2.5},
 "mass": [{"type": "sie", "centre": [0.1, -0.05], "q": 1.0, "phi": 0, "einstein_radius": 0.9}]}
JSON
printf '0.5 0.3\n# a comment\n-0.7 0.2\n\n1.1 -1.4\n' > points.txt
if ! "$bin/lens-eval" --model sis.json --points points.txt > out.txt 2> err.txt; then
  cat err.txt; fail "lens-eval failed"
fi
[[ "$(head -1 out.txt)" == "# x y alpha_x alpha_y kappa" ]] || fail "header line: $(head -1 out.txt)"
[[ "$(grep -vc '^#' out.txt)" == 3 ]] || fail "expected 3 result lines"
"$python" - <<'PY' || fail "values differ from the SIS closed form"
import math
for line in open("out.txt"):
    if line.startswith("#"):
        continue
    x, y, ax, ay, k = map(float, line.split())
    dx, dy = x - 0.1, y + 0.05
    r = math.hypot(dx, dy)
    for got, want in ((ax, 0.9 * dx / r), (ay, 0.9 * dy / r), (k, 0.9 / (2 * r))):
        assert abs(got - want) <= 1e-10 * max(1.0, abs(want)), (x, y, got, want)
PY
# stdin gives the same result; -o writes the same text.
"$bin/lens-eval" --model sis.json < points.txt > stdin.txt || fail "stdin input"
cmp -s out.txt stdin.txt || fail "stdin output differs"
"$bin/lens-eval" --model sis.json --points points.txt -o file.txt || fail "-o"
cmp -s out.txt file.txt || fail "-o output differs"

expect_error() {  # $1 = expected text in the one-line error, rest = command
  local want="$1"; shift
  "$@" > bad.txt 2> err.txt && fail "no error for: $*"
  [[ "$(wc -l < err.txt)" -eq 1 ]] || { cat err.txt; fail "error is not one line"; }
  grep -qF -- "$want" err.txt || { cat err.txt; fail "error does not say '$want'"; }
}
sed 's/"q": 1.0/"q": 1.5/' sis.json > q.json
expect_error "q.json[mass[0].q]" "$bin/lens-eval" --model q.json --points points.txt -o q-out.txt
[[ ! -e q-out.txt ]] || fail "output left behind after an error"
sed 's/"q": 1.0/"q": 0/' sis.json > q0.json
expect_error "q0.json[mass[0].q]" "$bin/lens-eval" --model q0.json --points points.txt
sed 's/"sie"/"sis_typo"/' sis.json > type.json
expect_error "type.json[mass[0].type]: unknown profile type" "$bin/lens-eval" --model type.json --points points.txt
sed 's/"einstein_radius": 0.9/"einstein_radius": 0.9, "slope": 2/' sis.json > extra.json
expect_error "extra.json[mass[0].slope]: unknown key" "$bin/lens-eval" --model extra.json --points points.txt
# A misspelled parameter is named as unknown, not reported as the right one missing.
sed 's/"einstein_radius"/"einstien_radius"/' sis.json > typo.json
expect_error "typo.json[mass[0].einstien_radius]: unknown key" "$bin/lens-eval" --model typo.json --points points.txt
printf '0.1 0.2\n0.3 nan\n' > badpoints.txt
expect_error "badpoints.txt[line 2]" "$bin/lens-eval" --model sis.json --points badpoints.txt
expect_error "missing.json" "$bin/lens-eval" --model missing.json --points points.txt
exit 0
