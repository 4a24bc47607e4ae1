#!/usr/bin/env bash
# scripts/timed.sh on a step killed part-way and run again (a sitting's end, then a resume):
# the finished step's record adds the killed attempt's sampled CPU and wall time
# (resumed_attempts, resumed_cpu_s, resumed_wall_s), tools/report/timings.py counts them in the
# step's cost and says so; a step that was never killed records no such fields; the command
# keeps its standard input; a failed command leaves no record.
set -uo pipefail
root="${SUBLENS_ROOT:?run through scripts/run-tests.sh}"
py="${PYTHON:-/usr/bin/python3}"
fail() { echo "FAIL: $*" >&2; exit 1; }
"$py" -c 'import json' || exit 77
[[ -x /usr/bin/time ]] || exit 77
export TIMED_SAMPLE_SECONDS=0.2
# A stand-in tool named as a DAG tool (timings.py groups steps by the command's name) that
# burns $1 seconds of CPU.
mkdir -p tools results/p1
cat > tools/galaxy <<PYEOF
#!$py
import sys, time
start = time.process_time()
while time.process_time() - start < float(sys.argv[1]):
    pass
PYEOF
chmod +x tools/galaxy

"$root/scripts/timed.sh" results/p1/fresh tools/galaxy 0.5 || fail "an uninterrupted step"
grep -q "resumed" results/p1/fresh.time && fail "a step never killed records resumed attempts: $(cat results/p1/fresh.time)"

# Killed (its whole process group, as at a sitting's end) after about 1.5 s of its 3 s of CPU.
setsid "$root/scripts/timed.sh" results/p1/step tools/galaxy 3 &
for _ in $(seq 1 100); do [[ -e results/p1/.step.time.partial ]] && break; sleep 0.05; done
sleep 1.5
group=$(ps -o pgid= -p $! | tr -d ' ')
[[ -n "$group" ]] || fail "the step ended before it was killed"
kill -KILL -- -"$group"; wait 2>/dev/null
[[ -e results/p1/step.time ]] && fail "a killed step left a record"
read -r sampled_cpu sampled_wall < results/p1/.step.time.partial || fail "no sample of the killed attempt"
"$py" -c "import sys; sys.exit(not 1.0 <= float('$sampled_cpu') <= 2.5)" || fail "the killed attempt's CPU sample is $sampled_cpu s (about 1.5 expected)"
"$root/scripts/timed.sh" results/p1/step tools/galaxy 1 || fail "the rerun"
record=$(cat results/p1/step.time)
grep -q " resumed_attempts=1 resumed_cpu_s=$sampled_cpu resumed_wall_s=" <<<"$record" || fail "the record lacks the killed attempt: $record"
[[ -e results/p1/.step.time.partial || -e results/p1/.step.time.killed ]] && fail "the finished step left its samples"

"$py" "$root/tools/report/timings.py" results --profile test -o timings.md || fail "timings.py"
RECORD="$record" "$py" - <<'PY' || fail "timings.md"
import os, re
record = dict(t.split("=", 1) for t in os.environ["RECORD"].split(" cmd=")[0].split())
text = open("timings.md").read()
row = next(line for line in text.splitlines() if line.startswith("| galaxy |"))
cells = [c.strip() for c in row.strip("|").split("|")]
count, total_wall, cpu = int(cells[1]), float(cells[2]), cells[5]
fresh = dict(t.split("=", 1) for t in open("results/p1/fresh.time").read().split(" cmd=")[0].split())
want_wall = float(fresh["wall_s"]) + float(record["wall_s"]) + float(record["resumed_wall_s"])
want_cpu = sum(float(r[k]) for r in (fresh, record) for k in ("cpu_user_s", "cpu_sys_s")) + float(record["resumed_cpu_s"])
assert count == 2, row
assert abs(total_wall - want_wall) < 0.11, (row, want_wall)
assert abs(float(cpu.split()[0]) - want_cpu) < 0.11, (row, want_cpu)
assert "1 steps were killed and resumed from their checkpoints (1 killed attempts)" in text, text
PY

echo piped | "$root/scripts/timed.sh" results/p1/cat cat > cat.out || fail "a piped step"
[[ "$(cat cat.out)" == piped ]] || fail "the command lost its standard input: '$(cat cat.out)'"
"$root/scripts/timed.sh" results/p1/bad false && fail "a failed command succeeded"
[[ -e results/p1/bad.time ]] && fail "a failed command left a record"
echo "timed_resume: killed attempt ${sampled_cpu} s CPU carried into the record and timings.md"
exit 0
