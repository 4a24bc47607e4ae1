#!/usr/bin/env bash
# Runs the GoogleTest suite and every tests/e2e/*.sh, then prints one closing line
# "tests: N passed, N failed" (exit non-zero when anything failed).
# An e2e script passes with exit 0, is skipped with 77, fails otherwise.
set -uo pipefail
cd "$(dirname "$0")/.."
mode="${1:-all}"
passed=0; failed=0; skipped=0
export SUBLENS_BIN="$PWD/bin" SUBLENS_ROOT="$PWD" PYTHON="${PYTHON:-/usr/bin/python3}"
scratch="$(mktemp -d "${TMPDIR:-/tmp}/sublens-tests.XXXXXX")"
trap 'rm -rf "$scratch"' EXIT

if [[ "$mode" != "--e2e-only" ]]; then
  bin/unit-tests --gtest_output="xml:$scratch/unit.xml" --gtest_brief=1
  header="$(grep -m1 '<testsuites' "$scratch/unit.xml" || true)"
  total="$(sed -n 's/.* tests="\([0-9]*\)".*/\1/p' <<<"$header")"
  failures="$(sed -n 's/.* failures="\([0-9]*\)".*/\1/p' <<<"$header")"
  errors="$(sed -n 's/.* errors="\([0-9]*\)".*/\1/p' <<<"$header")"
  disabled="$(sed -n 's/.* disabled="\([0-9]*\)".*/\1/p' <<<"$header")"
  if [[ -z "$total" ]]; then
    echo "unit-tests: no XML report (crashed?)" >&2; failed=$((failed + 1))
  else
    # GoogleTest's header counts a GTEST_SKIP as run: each skipped case carries <skipped.
    unit_skipped="$(grep -c '<skipped' "$scratch/unit.xml" || true)"
    bad=$((failures + errors))
    passed=$((passed + total - bad - disabled - unit_skipped)); failed=$((failed + bad))
    skipped=$((skipped + unit_skipped))
    echo "unit: $((total - bad - disabled - unit_skipped)) passed, $bad failed, $unit_skipped skipped"
  fi
fi

for script in $(ls tests/e2e/*.sh 2>/dev/null | sort); do
  name="$(basename "$script" .sh)"
  work="$scratch/$name"; mkdir -p "$work"
  start=$SECONDS
  if (cd "$work" && bash "$SUBLENS_ROOT/$script") >"$work.log" 2>&1; then
    status=0
  else
    status=$?
  fi
  elapsed=$((SECONDS - start))
  if ((status == 0)); then
    passed=$((passed + 1)); echo "e2e PASS $name (${elapsed}s)"
  elif ((status == 77)); then
    skipped=$((skipped + 1)); echo "e2e SKIP $name"
  else
    failed=$((failed + 1)); echo "e2e FAIL $name (exit $status, ${elapsed}s); its log:"
    sed 's/^/    /' "$work.log" | tail -40
  fi
done

echo "tests: $passed passed, $failed failed, $skipped skipped"
((failed == 0))
