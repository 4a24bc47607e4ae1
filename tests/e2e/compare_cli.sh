# compare: the shared CLI contract (--help, --version, usage errors) and its exit codes.
set -u
bin="$SUBLENS_BIN"
fail() { echo "FAIL: $*"; exit 1; }
"$bin/compare" --help | grep -q "tolerances" || fail "--help does not list --tolerances"
"$bin/compare" --version | grep -q "sublens" || fail "--version"
"$bin/compare" --no-such-option a b 2>err.txt; code=$?
[[ $code -eq 2 ]] || fail "unknown option exit $code, expected 2"
grep -q "no-such-option" err.txt || fail "usage error does not name the option"
"$bin/compare" missing.json other.json 2>err.txt; code=$?
[[ $code -eq 1 ]] || fail "missing file exit $code, expected 1"
grep -q "missing.json" err.txt || fail "error does not name the file"
echo '{"schema": "x", "version": 1, "a": 1.0, "s": "t"}' > a.json
echo '{"schema": "x", "version": 1, "a": 1.1, "s": "t"}' > b.json
"$bin/compare" a.json a.json >out.txt || fail "identical files differ"
"$bin/compare" a.json b.json >out.txt; code=$?
[[ $code -eq 5 ]] || fail "different files exit $code, expected 5"
grep -q "^a: value" out.txt || fail "difference not reported by key"
echo '{"schema": "sublens/tolerances", "version": 1, "rules": [{"match": "a", "abs": 0.2}]}' > tol.json
"$bin/compare" a.json b.json --tolerances tol.json >out.txt || fail "tolerance rule not applied"
echo '{"schema": "sublens/tolerances", "version": 2}' > badtol.json
"$bin/compare" a.json b.json --tolerances badtol.json 2>err.txt; code=$?
[[ $code -eq 3 ]] || fail "wrong schema version exit $code, expected 3"
grep -q "version 2" err.txt || fail "schema error does not name the version"
printf '{"a": ' > cut.json
"$bin/compare" cut.json a.json 2>err.txt; code=$?
[[ $code -eq 3 ]] || fail "truncated JSON exit $code, expected 3"
# --help says what is compared how: the default tolerance and the keys always ignored.
"$bin/compare" --help > help.txt || fail "compare --help"
grep -qF "by default abs = 1e-12, rel = 1e-09" help.txt || fail "--help does not give the default tolerance"
grep -qF "Always ignored (keys, globs): provenance provenance.* *.provenance.* *wall_s*" help.txt ||
  fail "--help does not list the ignored keys"
exit 0
