#!/usr/bin/env bash
# Replays committed results and diffs them against the files in git: does the code of this
# checkout, on this machine, give what results/ holds? (make PROFILE=full verify)
#
#   scripts/verify-results.sh [-r ROOT] [-p PROFILE] [-w WORK] [-j JOBS] [-o REPORT.md] TARGET.json...
#
# Each TARGET (a result under results/, e.g. results/p1/smooth/ebpl-parametric/cells/19.json)
# names in its provenance the command line that made it and its inputs with their sha256.
# In a scratch project root per target under WORK (bin/ and experiments/ linked to ROOT's),
# the datasets are made again by the DAG (make PROFILE=PROFILE RESULTS=WORK/results, full by
# default: galaxy, kappa-map, mge-fit, simulate; a dataset is the same dataset when its content
# is, whatever its header's provenance; so is the truth file simulate writes beside it, which a
# refine reads), every other input is copied from git and must have
# the sha256 the target recorded, and the command line is run as recorded, by this checkout's
# tool of the same name. The new file is
# compared with the committed one by bin/compare within experiments/verify-tolerances.json
# (provenance, paths and wall times ignored). Inputs that git does not hold (a pixelised
# fit's adapt image, samples) are not made: such a target reports what it lacks. A collect
# made before grids listed their parts as inputs takes its baseline and cells from git.
# ROOT: the project whose results/ and bin/ are used (default: this script's checkout); the
# TARGETs are paths inside it.
# Prints one line per target (same, differs, changed, missing or failed) and writes a Markdown
# table to REPORT (default: stdout only); exits 1 unless every target is the same, 2 on bad
# arguments or a target without provenance.
set -uo pipefail
invocation="$(printf '%q ' "$(basename "$0")" "$@")"  # for the report's provenance line
root="$(cd "$(dirname "$0")/.." && pwd)"
work="" jobs=2 report="" profile=full
while getopts "r:p:w:j:o:" flag; do
  case "$flag" in
    r) root="$(cd "$OPTARG" && pwd)" || exit 2 ;;
    p) profile="$OPTARG" ;;
    w) work="$OPTARG" ;;
    j) jobs="$OPTARG" ;;
    o) report="$OPTARG" ;;
    *) echo "usage: $0 [-r ROOT] [-p PROFILE] [-w WORK] [-j JOBS] [-o REPORT.md] TARGET.json..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[[ $# -gt 0 ]] || { echo "verify-results: no target given; expected result JSONs under results/" >&2; exit 2; }
[[ -z "$report" || "$report" == /* ]] || report="$PWD/$report"
python="${PYTHON:-/usr/bin/python3}"
[[ -n "$work" ]] || work="$(mktemp -d /tmp/sublens-verify.XXXXXX)"
mkdir -p "$work/results" && work="$(cd "$work" && pwd)" || exit 2
cd "$root" || exit 2

# The inputs of every target: datasets to make, files to copy (path<TAB>sha256).
plan="$work/plan.tsv"
"$python" - "$@" > "$plan" <<'PY' || exit 2
import json, os, re, sys
for target in sys.argv[1:]:
    try:
        provenance = json.load(open(target))["provenance"]
        inputs = [(entry["path"], entry["sha256"]) for entry in provenance["inputs"]]
        command = provenance["command_line"]
    except Exception as error:
        sys.exit(f"verify-results: {target}: no readable provenance (missing {error}); "
                 "expected a sublens result JSON with provenance.inputs and provenance.command_line")
    for path, sha in inputs:
        # A dataset and its truth file are made again by the DAG: their header or provenance
        # names the commit that made them, so their sha256 need not be the one recorded; the
        # replayed output's diff with the committed one is what decides.
        made = re.fullmatch(r"results/p\d/[^/]+/(dataset\.fits|truth\.json)", path)
        kind = "dataset" if made else "file"
        print(f"{target}\t{kind}\t{path}\t{sha}")
    # The checkout's own tool, whatever binary path the command line recorded (a run made by
    # binaries kept outside the tree names them by absolute path).
    program, _, arguments = command.partition(" ")
    print(f"{target}\tcommand\tbin/{os.path.basename(program)} {arguments}\t-")
PY

datasets=$(awk -F'\t' '$2 == "dataset" {print $3}' "$plan" | sort -u)
if [[ -n "$datasets" ]]; then
  echo "verify-results: making $(wc -w <<<"$datasets") dataset(s) in $work (make PROFILE=$profile)" >&2
  make -s -C "$root" -j"$jobs" PROFILE="$profile" RESULTS="$work/results" TOOL_DEPENDENCY=order-only \
    $(sed "s|^results/|$work/results/|" <<<"$datasets") > "$work/datasets.log" 2>&1 ||
    { tail -5 "$work/datasets.log" >&2; echo "verify-results: the datasets could not be made" >&2; exit 1; }
fi

# Each target replays in its own scratch root WORK/replays/N (bin/ and experiments/ linked,
# the datasets linked from WORK/results, its other inputs copied from git), so targets of one
# folder run in parallel without one's output being another's input. The inputs are set up
# first, in one pass: each target is then runnable or has a verdict already.
verdicts="$work/verdicts.tsv" runnable="$work/runnable.txt"
: > "$verdicts"; : > "$runnable"
n=0
for target in "$@"; do
  n=$((n + 1))
  scratch="$work/replays/$n"
  rm -rf "$scratch"; mkdir -p "$scratch"
  ln -sfn "$root/bin" "$scratch/bin"
  ln -sfn "$root/experiments" "$scratch/experiments"
  verdict=""
  while IFS=$'\t' read -r kind path sha; do
    [[ -z "$verdict" ]] || continue
    if [[ "$kind" == dataset ]]; then
      mkdir -p "$scratch/$(dirname "$path")" && ln -sfn "$work/$path" "$scratch/$path"
    elif [[ "$kind" == file && ! -f "$root/$path" ]]; then
      verdict="missing	$target	input $path is not in git (made by the DAG, not committed)"
    elif [[ "$kind" == file && "$(sha256sum "$root/$path" | cut -d' ' -f1)" != "$sha" ]]; then
      verdict="changed	$target	input $path changed since the target was made"
    elif [[ "$kind" == file && "$path" == results/* ]]; then
      mkdir -p "$scratch/$(dirname "$path")" && cp -p "$root/$path" "$scratch/$path"
    fi
  done < <(awk -F'\t' -v t="$target" '$1 == t {print $2 "\t" $3 "\t" $4}' "$plan")
  # A collect made before grids recorded their parts as inputs: its folder's baseline and
  # cells from git (unchecked; a later grid lists each with its sha256 above).
  command=$(awk -F'\t' -v t="$target" '$1 == t && $2 == "command" {print $3}' "$plan")
  if [[ -z "$verdict" && "$command" == *" --collect"* ]] && ! grep -q "^$target	file	.*/cells/" "$plan"; then
    folder=$(dirname "$target")
    mkdir -p "$scratch/$folder/cells"
    cp -p "$root/$folder/baseline.json" "$scratch/$folder/" 2>/dev/null &&
      cp -p "$root/$folder"/cells/*.json "$scratch/$folder/cells/" 2>/dev/null ||
      verdict="missing	$target	its baseline or cells are not in git"
  fi
  if [[ -n "$verdict" ]]; then echo "$verdict" >> "$verdicts"; else echo "$n $target" >> "$runnable"; fi
done

replay() {
  local n="$1" target="$2"
  local scratch="$work/replays/$n"
  local out="$scratch/$target" log="$scratch/replay.log"
  local command
  command=$(awk -F'\t' -v t="$target" '$1 == t && $2 == "command" {print $3}' "$plan")
  rm -f "$out"
  (cd "$scratch" && eval "$command") > "$log" 2>&1 ||
    { echo "failed	$target	$(tail -1 "$log")"; return; }
  [[ -f "$out" ]] || { echo "failed	$target	the command did not write it"; return; }
  "$root/bin/compare" "$out" "$root/$target" --tolerances "$root/experiments/verify-tolerances.json" \
    > "$log.compare" 2>&1
  case $? in
    0) echo "same	$target	within experiments/verify-tolerances.json" ;;
    5) echo "differs	$target	$(grep -v '^$' "$log.compare" | head -2 | tr '\n' ' ')" ;;
    *) echo "failed	$target	compare: $(tail -1 "$log.compare")" ;;
  esac
}
export -f replay
export root work plan

lines=$( (cat "$verdicts"; xargs -r -a "$runnable" -P "$jobs" -L1 bash -c 'replay "$1" "$2"' _) | sort -t$'\t' -k2)
printf '%s\n' "$lines" | awk -F'\t' '{printf "%-8s %s  %s\n", $1, $2, $3}'
if [[ -n "$report" ]]; then
  {
    echo "| result | verdict | detail |"
    echo "| --- | --- | --- |"
    printf '%s\n' "$lines" | awk -F'\t' '{printf "| `%s` | %s | %s |\n", $2, $1, $3}'
    echo
    echo "Made by \`scripts/verify-results.sh\` at commit \`$(git -C "$root" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)\`: \`${invocation% }\`"
  } > "$report.tmp" && mv "$report.tmp" "$report"
fi
! grep -qv "^same" <<<"$lines"
