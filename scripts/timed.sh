#!/usr/bin/env bash
# Runs a DAG step and records its wall time, CPU time and peak memory (issue 9 item 4).
#   scripts/timed.sh TARGET COMMAND [ARGS...]
# writes TARGET.time, one line "wall_s=<s> max_rss_kb=<KB> exit=<code> cpu_user_s=<s>
# cpu_sys_s=<s> cmd=<command>" (the CPU times with GNU time only; on a shared machine they, not
# the wall time, measure a step's cost), and
# exits with the command's status. The record is written through a temporary file and only
# for a successful command, so a .time file always belongs to a finished step.
set -uo pipefail
if (($# < 2)); then
  echo "timed.sh: usage: timed.sh TARGET COMMAND [ARGS...]" >&2
  exit 2
fi
target="$1"; shift
record="$target.time"
tmp="$(dirname "$target")/.$(basename "$target").time.tmp"
mkdir -p "$(dirname "$target")"
if [[ -x /usr/bin/time ]]; then
  /usr/bin/time -o "$tmp" -f "wall_s=%e max_rss_kb=%M exit=%x cpu_user_s=%U cpu_sys_s=%S" "$@"
  status=$?
else
  # Without GNU time: bash's clock for the wall time; the peak memory is unknown.
  start=$(date +%s.%N)
  "$@"
  status=$?
  end=$(date +%s.%N)
  printf 'wall_s=%.2f max_rss_kb=NA exit=%d\n' "$(echo "$end - $start" | bc)" "$status" >"$tmp"
fi
if ((status == 0)); then
  # GNU time prints "Command exited with non-zero status" lines only on failure; keep the last line.
  line="$(tail -n 1 "$tmp")"
  printf '%s cmd=%s\n' "$line" "$(basename "$1") ${*:2}" >"$tmp"
  mv -f "$tmp" "$record"
else
  rm -f "$tmp"
fi
exit "$status"
