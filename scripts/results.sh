#!/usr/bin/env bash
# Regenerates docs/RESULTS.md's tables and docs/figures/results-*.png from the shipped policies and selector:
# the paper's Figs. 6-8, the Bezier baseline, the past-the-paper levels and the mixture against the generalist
# and the oracle. Every run is seeded and rollout's output does not depend on its thread count, so the same
# shipped files give the same bytes. Resumable: the evaluations' records in OUT_DIR are kept and reused.
# Usage: scripts/results.sh [BUILD_DIR [OUT_DIR]]   (defaults build, out/results)
#   STAGE=eval  only run the evaluations;  STAGE=docs  only rebuild the tables and figures from OUT_DIR
#   SPAWN=N     another spawn seed for every evaluation (with STAGE=eval only; default 61)
#   PARTS=list  the evaluations to run, in this order (default all): courses, pastcourses, fig6, traces, beyond,
#               bezier, generalist; several processes given different parts share the work
# On 2 cores (AMD EPYC) the evaluations take about an hour of CPU time; the tables and figures a minute.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
OUT="${2:-$ROOT/out/results}"
STAGE="${STAGE:-all}"
# SPAWN: the spawn seed of every evaluation; another seed repeats them (docs/RESULTS.md, "Both sets of courses, two
# spawn seeds": SPAWN=62 STAGE=eval PARTS=courses,pastcourses), but only docs/RESULTS.md's own, 61, may write it.
SPAWN="${SPAWN:-61}"
if [ "$SPAWN" != 61 ] && [ "$STAGE" != eval ]; then
  echo "results.sh: SPAWN=$SPAWN: only STAGE=eval (docs/RESULTS.md reports spawn seed 61)" >&2; exit 2
fi
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
export PATH="$BUILD/bin:$PATH"
# shellcheck source=../bench/kind_flags.sh
. "$ROOT/bench/kind_flags.sh"
# shellcheck source=mixture.sh
. "$ROOT/scripts/mixture.sh"

# Seeds no training run, selector fit or earlier evaluation used (training grids 1-7, their evaluation grids
# 1001-1007, the selector 1-4, docs/experts.md 4242-4248 and 5001, docs/selector.md's courses 20-22 and 40-45,
# bench/selector/pick.sh's validation courses 7201-7203 and 7211-7213):
# grids 6100 + k, past-the-paper grids 6120 + k, courses 6201-6203, past-the-paper courses 6211-6213, spawn points 61.
GRID_SEED=6100; BEYOND_SEED=6120  # SPAWN: above
PER_TILE=50           # 10 levels x 2 tiles x 50 = 100 episodes a level
COURSE_EPISODES=40    # 3 courses x 40 = 120 episodes a controller

# run_once FILE CMD...: runs CMD (which writes FILE atomically) unless FILE exists.
run_once() {
  local file=$1; shift
  [ -f "$file" ] && return 0
  echo "results: $(basename "$file") ($(date -u +%T))" >&2
  "$@"
}

# part NAME: whether PARTS asks for this part of the evaluations.
part() { [[ ",${PARTS:-courses,pastcourses,fig6,traces,beyond,bezier,generalist}," == *",$1,"* ]]; }

evaluate() {
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2
  local i kind
  for i in "${!KINDS7[@]}"; do
    kind=${KINDS7[$i]}
    # shellcheck disable=SC2046
    run_once "$OUT/grid-$kind.mp" terrain-gen $(kind_flags "$kind") --rows 10 --cols 2 --seed $((GRID_SEED + i)) \
      -o "$OUT/grid-$kind.mp"
  done
  # The mixture against the generalist and the oracle on three mixed courses of all seven kinds.
  part courses && for i in "${!COURSES[@]}"; do
    run_once "$OUT/course$((i + 1)).mp" terrain-gen --course "${COURSES[$i]}" --seed $((6201 + i)) \
      -o "$OUT/course$((i + 1)).mp"
    course_runs "$OUT" "course$((i + 1))" "$COURSE_EPISODES" "$SPAWN"
  done
  # The same against each other on three courses past the paper (scripts/mixture.sh's PAST_COURSES).
  part pastcourses && for i in "${!PAST_COURSES[@]}"; do
    run_once "$OUT/pastcourse$((i + 1)).mp" terrain-gen --course "${PAST_COURSES[$i]}" --levels "$ROOT/$PAST_COURSE_LEVELS" \
      --seed $((6211 + i)) -o "$OUT/pastcourse$((i + 1)).mp"
    course_runs "$OUT" "pastcourse$((i + 1))" "$COURSE_EPISODES" "$SPAWN"
  done
  # Fig. 6-8: each kind's expert on its kind.
  part fig6 && for kind in "${KINDS7[@]}"; do
    run_once "$OUT/fig6-$kind-expert.rollout" rollout --policy "$ROOT/share/policies/$kind.policy" \
      --terrain "$OUT/grid-$kind.mp" --episodes-per-tile "$PER_TILE" --seed "$SPAWN" --summary-only \
      -o "$OUT/fig6-$kind-expert.rollout"
  done
  # Figs. 7 and 8 over time: one crossing of level 10 (10 cm steps, 14.5 degrees) by each ascending kind's expert.
  part traces && for kind in "${ASCENDING[@]}"; do
    run_once "$OUT/trace-$kind.rollout" rollout --policy "$ROOT/share/policies/$kind.policy" \
      --terrain "$OUT/grid-$kind.mp" --tiles 18 --seed "$SPAWN" -o "$OUT/trace-$kind.rollout"
  done
  # Past the paper: the ascending experts on share/terrains/beyond.csv (10.5-15 cm steps, 16-35 degrees).
  part beyond && for i in "${!ASCENDING[@]}"; do
    kind=${ASCENDING[$i]}
    # shellcheck disable=SC2046
    run_once "$OUT/beyond-$kind.mp" terrain-gen $(kind_flags "$kind") --levels "$ROOT/share/terrains/beyond.csv" \
      --rows 10 --cols 2 --seed $((BEYOND_SEED + i)) -o "$OUT/beyond-$kind.mp"
    run_once "$OUT/beyond-$kind-expert.rollout" rollout --policy "$ROOT/share/policies/$kind.policy" \
      --terrain "$OUT/beyond-$kind.mp" --episodes-per-tile "$PER_TILE" --seed "$SPAWN" --summary-only \
      -o "$OUT/beyond-$kind-expert.rollout"
  done
  # The Bezier-gait baseline (the paper's previous controller): stairs up with 200 s episodes (it walks at
  # 0.093 m/s: a 10 m tile takes it about 100 s), and its speed on flat ground.
  part bezier && run_once "$OUT/fig6-stairs-up-bezier.rollout" rollout --controller bezier --terrain "$OUT/grid-stairs-up.mp" \
    --episodes-per-tile "$PER_TILE" --episode-length 200 --seed "$SPAWN" --summary-only \
    -o "$OUT/fig6-stairs-up-bezier.rollout"
  part bezier && run_once "$OUT/bezier-flat.rollout" rollout --controller bezier --terrain "$OUT/grid-flat.mp" --levels 1 \
    --episodes-per-tile "$PER_TILE" --episode-length 60 --seed "$SPAWN" --summary-only -o "$OUT/bezier-flat.rollout"
  # The generalist on every kind, for Fig. 6 beside the experts.
  part generalist && for kind in "${KINDS7[@]}"; do
    run_once "$OUT/fig6-$kind-generalist.rollout" rollout --policy "$ROOT/share/policies/generalist.policy" \
      --terrain "$OUT/grid-$kind.mp" --episodes-per-tile "$PER_TILE" --seed "$SPAWN" --summary-only \
      -o "$OUT/fig6-$kind-generalist.rollout"
  done
  return 0
}

case "$STAGE" in
  eval) evaluate ;;
  docs) "$ROOT/scripts/results_docs.py" "$ROOT" "$OUT" ;;
  all) evaluate; "$ROOT/scripts/results_docs.py" "$ROOT" "$OUT" ;;
  *) echo "results.sh: STAGE must be eval, docs or all, got '$STAGE'" >&2; exit 2 ;;
esac
