#!/usr/bin/env bash
# The mixture against its oracle and against each single expert on three mixed courses (four kinds each).
# Usage: bench/selector/courses.sh OUT_DIR SELECTOR KIND=POLICY...
#   SINGLES="NAME=POLICY ...": more single policies to run alone on every course (e.g. generalist=...)
#   EPISODES (default 40) for the mixture and the oracle, SINGLE_EPISODES (default 20) for each single policy
#   DEFAULT_EXPERT (default rough-down): the kind whose expert acts until the first window; MOE_ARGS: more moe-run flags
# Kinds without an expert of their own must be given a stand-in (e.g. slope-down=flat.policy): the selector names
# all seven kinds. The mixture's and the oracle's default expert (acting until the first 5 s window exists) is
# rough-down's, the best single policy on these courses (docs/selector.md); stairs-up's fell at once onto the
# descents of level 10.
set -euo pipefail
out=$1
selector=$2
shift 2
mkdir -p "$out"
experts=()
for spec in "$@"; do experts+=(--expert "$spec"); done
# shellcheck source=../../scripts/kinds.sh
. "$(dirname "$0")/../../scripts/kinds.sh"
courses=("${SELECTOR_COURSES[@]}")
n=${EPISODES:-40}
singles=${SINGLE_EPISODES:-20}
run=(--threads 1 --seed 11)
for i in "${!courses[@]}"; do
  c=course$((i + 1))
  terrain-gen --course "${courses[$i]}" --seed $((20 + i)) -o "$out/$c.mp"
  # shellcheck disable=SC2086
  moe-run --selector "$selector" "${experts[@]}" --default-expert "${DEFAULT_EXPERT:-rough-down}" ${MOE_ARGS:-} \
    --terrain "$out/$c.mp" --episodes-per-tile "$n" "${run[@]}" -o "$out/$c-moe.mp"
  # shellcheck disable=SC2086
  moe-run --oracle "${experts[@]}" --default-expert "${DEFAULT_EXPERT:-rough-down}" ${MOE_ARGS:-} --terrain "$out/$c.mp" \
    --episodes-per-tile "$n" "${run[@]}" -o "$out/$c-oracle.mp"
  # shellcheck disable=SC2086
  for spec in "$@" ${SINGLES:-}; do
    kind=${spec%%=*}
    policy=${spec#*=}
    # One run per policy file (stand-ins are not run twice).
    grep -q "$policy" "$out/.done-$c" 2>/dev/null && continue
    rollout --policy "$policy" --terrain "$out/$c.mp" --episodes-per-tile "$singles" "${run[@]}" --summary-only \
      -o "$out/$c-single-$kind.mp"
    echo "$policy" >> "$out/.done-$c"
  done
done
for i in "${!courses[@]}"; do
  c=course$((i + 1))
  echo "== $c: ${courses[$i]}"
  labels=()
  files=("$out/$c-moe.mp" "$out/$c-oracle.mp")
  labels+=(-l moe -l oracle)
  for f in "$out/$c"-single-*.mp; do files+=("$f"); labels+=(-l "$(basename "$f" .mp | sed "s/^$c-single-//")"); done
  metrics success "${files[@]}" "${labels[@]}" --by controller
  metrics selection "$out/$c-moe.mp" "$out/$c-oracle.mp" -l moe -l oracle
done
