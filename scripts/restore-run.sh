#!/usr/bin/env bash
# Restores a long `make reproduce` on another machine from the copy of its small outputs
# (scripts/copy-small-outputs.py, e.g. results/fresh-run/), so that make runs only what the run
# had not finished.
#
#   scripts/restore-run.sh COPY [MAKE_VARIABLES...] [GOAL...]   (at a clone's root, tools built)
#
# COPY is the copied results folder (its p1/, p2/, galaxy/, figures/ ...). MAKE_VARIABLES are
# the run's, e.g. PROFILE=full TOOL_DEPENDENCY=order-only; RESULTS=DIR among them restores into
# DIR (default results/). GOAL is the run's make goal (default reproduce). Steps:
#   1. the results folder's committed copies of those folders are removed (git rm) and the
#      copy's put in their place; make.start beside the results folder marks the restore
#      (copy-small-outputs --newer it);
#   2. the datasets (whose FITS the copy does not hold) are made again from the copied light and
#      MGE fits; then every copied smooth fit is run again, which reuses its finished searches by
#      the datasets' content sha256 (and remakes their fit images): a dataset that came out
#      different would make a search start afresh, so a restore that is not faithful shows here
#      as a smooth.json that is not the copy's byte for byte (or a fit still running after
#      RESTORE_FIT_SECONDS), and is stopped;
#   3. the step times those reruns overwrote are put back from the copy, and every restored file
#      is given one modification time, so make sees the restored steps as up to date;
#   4. prints the steps make would still run.
# The restored baselines, cells, grids, mesh-noise runs and refines are trusted as copied (their
# results name the dataset sha256 and smooth fit they were made from; collects and refines check
# those). Checkpoints and refine samples in the copy (copy-small-outputs --also, --gzip) come
# with it, the gzipped ones unpacked.
set -euo pipefail
[[ $# -ge 1 ]] || { echo "usage: restore-run.sh COPY [MAKE_VARIABLES...] [GOAL...]" >&2; exit 2; }
copy=$(realpath "$1"); shift
[[ -d "$copy" ]] || { echo "restore-run: $copy: not a folder; expected the copied results" >&2; exit 1; }
[[ -x bin/fit-smooth && -f experiments/reproduce.mk ]] \
  || { echo "restore-run: $PWD/bin/fit-smooth: missing; expected to run at the root of a clone with its tools built (make tools)" >&2; exit 1; }
results=results
variables=() goals=()
for argument in "$@"; do
  if [[ "$argument" == *=* ]]; then variables+=("$argument"); else goals+=("$argument"); fi
  [[ "$argument" == RESULTS=* ]] && results=${argument#RESULTS=}
done
((${#goals[@]})) || goals=(reproduce)
set -- "${variables[@]}"
mkdir -p "$results"
folders=()
for d in "$copy"/*/; do
  name=$(basename "$d")
  [[ "$name" == comparison || "$name" == bench || "$name" == quick ]] && continue
  folders+=("$name")
done
echo "restore-run: restoring ${folders[*]} from $copy" >&2

# 1. the copy replaces the clone's committed results of the same folders
touch "$(dirname "$results")/make.start"
for name in "${folders[@]}"; do
  if [[ -e "$results/$name" ]]; then
    git rm -r -q --ignore-unmatch "$results/$name" 2>/dev/null || true
    rm -rf "${results:?}/$name"
  fi
  cp -a "$copy/$name" "$results/$name"
  find "$results/$name" -name '*.fits.gz' -exec gunzip -f {} +  # copy-small-outputs --gzip
done

# 2. the datasets, then the smooth fits (reused by content)
mapfile -t datasets < <(cd "$results" && find . -name dataset.fits.time | sed "s#^\./#$results/#; s#\.time\$##" | sort)
mapfile -t truths < <(printf '%s\n' "${datasets[@]}" | sed 's#dataset\.fits$#truth.json#')
mapfile -t smooth_fits < <(cd "$results" && find . -name smooth.json -path '*/*/*/*' | sed "s#^\./#$results/#" | sort)
echo "restore-run: ${#datasets[@]} datasets, ${#smooth_fits[@]} smooth fits" >&2
make -j"$(nproc)" "$@" "${datasets[@]}" "${truths[@]}" >&2
# A faithful restore reuses every search in about a second; a fit still running after
# RESTORE_FIT_SECONDS (default 600; the full profile's 36 smooth-fit steps took under 80 s on 2 cores) means a
# dataset differs, and the restore stops.
limit=${RESTORE_FIT_SECONDS:-600}
if ! timeout "$limit" make -j"$(nproc)" "$@" "${smooth_fits[@]}" >&2; then
  echo "restore-run: the smooth fits did not all reuse their finished searches within ${limit} s (a dataset differs from the copied run's?); stopped" >&2
  exit 1
fi
# A reused fit writes its smooth.json byte for byte as the run did (same searches, same
# provenance); one that differs was fitted afresh to a dataset that is not the run's.
differing=()
for fit in "${smooth_fits[@]}"; do
  cmp -s "$fit" "$copy/${fit#"$results"/}" || differing+=("$fit")
done
if ((${#differing[@]})); then
  echo "restore-run: ${differing[0]}: differs from the copy's (${#differing[@]} of ${#smooth_fits[@]} smooth fits); expected the finished searches reused byte for byte (a dataset differs from the copied run's?); stopped" >&2
  exit 1
fi

# 3. the copy's step times back, and one time for every restored file
restored_times=0
while IFS= read -r -d '' time_file; do
  relative=${time_file#"$results"/}
  if [[ -f "$copy/$relative" ]] && ! cmp -s "$time_file" "$copy/$relative"; then
    cp -p "$copy/$relative" "$time_file"; restored_times=$((restored_times + 1))
  fi
done < <(find "${folders[@]/#/$results/}" -name '*.time' -print0)
stamp=$(date +%s)
find "${folders[@]/#/$results/}" -type f -print0 | xargs -0 touch -d "@$stamp"
echo "restore-run: $restored_times step times put back from the copy; restored files dated $(date -u -d "@$stamp" +%FT%TZ)" >&2

# 4. what is left
echo "restore-run: steps make would run (make -n $* ${goals[*]}):" >&2
make -n "$@" "${goals[@]}" 2>/dev/null | grep -o 'scripts/timed.sh [^ ]*' | awk '{print $2}' \
  | sed 's#/cells/[0-9]*\.json$#/cells/*#' | sort | uniq -c >&2 || true
