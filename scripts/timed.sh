#!/usr/bin/env bash
# Runs a DAG step and records its wall time, CPU time and peak memory (issue 9 item 4).
#   scripts/timed.sh TARGET COMMAND [ARGS...]
# writes TARGET.time, one line "wall_s=<s> max_rss_kb=<KB> exit=<code> cpu_user_s=<s>
# cpu_sys_s=<s> cmd=<command>" (the CPU times with GNU time only; on a shared machine they, not
# the wall time, measure a step's cost), and
# exits with the command's status. The record is written through a temporary file and only
# for a successful command, so a .time file always belongs to a finished step.
#
# A step killed part-way (a sitting's end) and run again resumes from its checkpoint, and GNU
# time then sees only the last attempt. So while the command runs, its CPU and wall time so far
# are sampled every TIMED_SAMPLE_SECONDS (30) into .TARGET.time.partial; the next attempt adds
# a leftover sample to .TARGET.time.killed, and the finished step's record gains
# "resumed_attempts=<n> resumed_cpu_s=<s> resumed_wall_s=<s>" (each up to one sampling interval
# short), which tools/report/timings.py adds to the step's cost.
set -uo pipefail
if (($# < 2)); then
  echo "timed.sh: usage: timed.sh TARGET COMMAND [ARGS...]" >&2
  exit 2
fi
target="$1"; shift
record="$target.time"
hidden="$(dirname "$target")/.$(basename "$target").time"
tmp="$hidden.tmp" partial="$hidden.partial" killed="$hidden.killed"
mkdir -p "$(dirname "$target")"

# An earlier attempt's last sample: add it to the killed attempts' totals.
if [[ -f "$partial" ]]; then
  read -r p_cpu p_wall < "$partial" || true
  k_n=0 k_cpu=0 k_wall=0
  [[ -f "$killed" ]] && read -r k_n k_cpu k_wall < "$killed"
  awk -v n="$k_n" -v c="$k_cpu" -v w="$k_wall" -v pc="${p_cpu:-0}" -v pw="${p_wall:-0}" \
    'BEGIN { printf "%d %.2f %.2f\n", n + 1, c + pc, w + pw }' > "$killed.tmp" && mv -f "$killed.tmp" "$killed"
  rm -f "$partial"
fi

# CPU seconds (user + system) of a process and its reaped children, from /proc (0 when gone).
ticks=$(getconf CLK_TCK 2>/dev/null || echo 100)
cpu_of() {
  local stat
  stat=$(cat "/proc/$1/stat" 2>/dev/null) || { echo 0; return; }
  # Fields after the parenthesised command name: utime stime cutime cstime are 12-15 there.
  awk -v t="$ticks" '{ sub(/^.*\) /, ""); printf "%.2f\n", ($12 + $13 + $14 + $15) / t }' <<<"$stat"
}
sample_until_done() {  # $1: the pid of GNU time (or of the command); its child is the tool
  local watched=$1 start=$SECONDS child cpu sleeper=""
  trap '[[ -n "$sleeper" ]] && kill "$sleeper" 2>/dev/null; exit 0' TERM
  while kill -0 "$watched" 2>/dev/null; do
    sleep "${TIMED_SAMPLE_SECONDS:-30}" & sleeper=$!
    wait "$sleeper" 2>/dev/null
    child=$(cat "/proc/$watched/task/$watched/children" 2>/dev/null | awk '{print $1}')
    cpu=$(cpu_of "${child:-$watched}")
    [[ "$cpu" == 0 ]] && continue
    printf '%s %d\n' "$cpu" $((SECONDS - start)) > "$partial.tmp" && mv -f "$partial.tmp" "$partial"
  done
}

# The command runs as a background job so that the sampler knows its pid; "0<&0" keeps its
# standard input (a background job's default is /dev/null). Without GNU time: bash's clock for
# the wall time, and the peak memory is unknown.
timer=()
[[ -x /usr/bin/time ]] && timer=(/usr/bin/time -o "$tmp" -f "wall_s=%e max_rss_kb=%M exit=%x cpu_user_s=%U cpu_sys_s=%S")
start=$(date +%s.%N)
"${timer[@]}" "$@" 0<&0 &
command_pid=$!
sample_until_done "$command_pid" </dev/null >/dev/null 2>&1 &
sampler_pid=$!
wait "$command_pid"
status=$?
if ((${#timer[@]} == 0)); then
  printf 'wall_s=%.2f max_rss_kb=NA exit=%d\n' "$(echo "$(date +%s.%N) - $start" | bc)" "$status" >"$tmp"
fi
kill "$sampler_pid" 2>/dev/null; wait "$sampler_pid" 2>/dev/null
if ((status == 0)); then
  # GNU time prints "Command exited with non-zero status" lines only on failure; keep the last line.
  line="$(tail -n 1 "$tmp")"
  resumed=""
  if [[ -f "$killed" ]]; then
    read -r k_n k_cpu k_wall < "$killed"
    resumed=" resumed_attempts=$k_n resumed_cpu_s=$k_cpu resumed_wall_s=$k_wall"
  fi
  printf '%s%s cmd=%s\n' "$line" "$resumed" "$(basename "$1") ${*:2}" >"$tmp"
  mv -f "$tmp" "$record"
  rm -f "$partial" "$killed"
else
  rm -f "$tmp"  # the last sample stays in $partial: a rerun that resumes counts it
fi
exit "$status"
