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
courses=("flat@3,stairs-up:7,slope-up:5@5,flat@2,rough-down:6@5"
         "flat@2,stairs-down:6,flat@3,rough-up:5@5,slope-down:4@5"
         "flat@2,slope-down:6@6,stairs-up:3,flat@2,stairs-down:8"
         "flat@2,rough-up:8@6,flat@2,slope-up:8@5,stairs-down:3"
         "flat@2,stairs-up:9,stairs-down:9,flat@2,slope-up:3@5"
         "flat@2,rough-down:3@5,slope-down:9@5,flat@3,stairs-up:2")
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
