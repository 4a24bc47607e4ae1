# Sourced by the bad-input e2e tests. expect_tool_error NAME PATTERN TOOL ARGS...: bin/TOOL ARGS
# -q -o out-NAME fails, its stderr is one line matching PATTERN (grep), and out-NAME does not
# exist (no partial output). Needs $bin and fail().
expect_tool_error() {
  local name="$1" pattern="$2" tool="$3"; shift 3
  if "$bin/$tool" "$@" -q -o "out-$name" 2> "err-$name.txt"; then fail "$name: accepted"; fi
  [[ $(wc -l < "err-$name.txt") -eq 1 ]] || fail "$name: not one error line: $(cat "err-$name.txt")"
  grep -q -- "$pattern" "err-$name.txt" || fail "$name: message '$(cat "err-$name.txt")' lacks '$pattern'"
  [[ ! -e "out-$name" ]] || fail "$name: wrote output"
  echo "$name: $(cat "err-$name.txt")"
}
