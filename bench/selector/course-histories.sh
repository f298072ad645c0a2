#!/usr/bin/env bash
# Histories on mixed courses (training courses, not courses.sh's), for a selector that meets junctions in training:
# the mixture itself (the data it meets in use) and every expert alone.
# Usage: bench/selector/course-histories.sh OUT_DIR SELECTOR KIND=POLICY...
set -euo pipefail
out=$1
selector=$2
shift 2
mkdir -p "$out"
experts=()
for spec in "$@"; do experts+=(--expert "$spec"); done
# shellcheck source=../../scripts/kinds.sh
. "$(dirname "$0")/../../scripts/kinds.sh"
courses=("${HISTORY_COURSES[@]}")
hist=(--history 5 --history-every 0.5 --summary-only --threads 1 --seed 3)
for i in "${!courses[@]}"; do
  c=train-course$((i + 1))
  terrain-gen --course "${courses[$i]}" --seed $((40 + i)) -o "$out/$c.mp"
  moe-run --selector "$selector" "${experts[@]}" --default-expert stairs-up --terrain "$out/$c.mp" \
    --episodes-per-tile "${EPISODES:-10}" "${hist[@]}" -o "$out/history-$c-moe.mp"
  done_policies=()
  for spec in "$@"; do
    policy=${spec#*=}
    [[ " ${done_policies[*]:-} " == *" $policy "* ]] && continue
    done_policies+=("$policy")
    rollout --policy "$policy" --terrain "$out/$c.mp" --episodes-per-tile "${SINGLE_EPISODES:-4}" "${hist[@]}" \
      -o "$out/history-$c-${spec%%=*}.mp"
  done
done
