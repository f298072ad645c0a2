#!/usr/bin/env bash
# Picks among selector fits by what they are for: the mixture's success on validation courses, shaped like
# docs/RESULTS.md's three (all seven kinds, 10 segments) but on terrain seeds 7201-7203 and spawn seed 71, which
# no training, fit or reported evaluation uses. Window accuracy alone does not tell fits apart there: fits of
# the same data from other seeds score alike on held-out windows and 10 points apart on courses
# (docs/selector.md, "Picking a fit").
# Usage: bench/selector/pick.sh OUT_DIR SELECTOR...   (the programs on PATH; the experts: share/policies/KIND.policy)
#   EPISODES per course (default 20); DEFAULT_EXPERT (default scripts/mixture.sh's MIXTURE_DEFAULT, as
#   docs/RESULTS.md); MOE_ARGS: more moe-run flags (e.g. "--min-dwell 2 --margin 0.3"), to pick those settings
#   the same way; PAST=1: courses shaped like docs/RESULTS.md's past the paper (scripts/kinds.sh's PAST_COURSES)
#   on terrain seeds 7211-7213 instead
# Prints one row per selector: successes of the 3 x EPISODES episodes, with the 95 % interval; OUT_DIR/picked
# names the best (the first of equals).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
out=$1
shift
mkdir -p "$out"
# shellcheck source=../../scripts/mixture.sh
. "$ROOT/scripts/mixture.sh"
courses=("${COURSES[@]}")  # scripts/kinds.sh
levels=() first_seed=7201
if [ -n "${PAST:-}" ]; then courses=("${PAST_COURSES[@]}"); levels=(--levels "$ROOT/$PAST_COURSE_LEVELS"); first_seed=7211; fi
mapfile -t experts < <(expert_flags)
for i in "${!courses[@]}"; do
  terrain-gen --course "${courses[$i]}" "${levels[@]}" --seed $((first_seed + i)) -o "$out/course$((i + 1)).mp"
done
best="" best_k=-1
echo "selector,episodes,successes,success_rate,ci95_low,ci95_high"
for selector in "$@"; do
  name=$(basename "$selector" .selector)
  files=()
  for i in "${!courses[@]}"; do
    r="$out/course$((i + 1))-$name.rollout"
    # shellcheck disable=SC2086
    moe-run --selector "$selector" "${experts[@]}" --default-expert "${DEFAULT_EXPERT:-$MIXTURE_DEFAULT}" ${MOE_ARGS:-} \
      --terrain "$out/course$((i + 1)).mp" --episodes-per-tile "${EPISODES:-20}" --seed 71 --episode-length 120 \
      --summary-only -o "$r"
    files+=("$r")
  done
  row=$(metrics success "${files[@]}" --by controller -f csv | tail -n 1 | cut -d, -f2-)
  echo "$name,$row"
  k=$(echo "$row" | cut -d, -f2)
  if [ "$k" -gt "$best_k" ]; then best=$selector; best_k=$k; fi
done
echo "$best" > "$out/picked"
