#!/usr/bin/env bash
# Regenerates docs/RESULTS.md's tables and docs/figures/results-*.png from the shipped policies and selector:
# the paper's Figs. 6-8, the Bezier baseline, the past-the-paper levels, the mixture against the generalist
# and the oracle, and changing terrain (random mixed courses). Every run is seeded and rollout's output does not
# depend on its thread count, so the same shipped files give the same bytes. Resumable: the evaluations' records in
# OUT_DIR are kept and reused.
# Usage: scripts/results.sh [BUILD_DIR [OUT_DIR]]   (defaults build, out/results)
#   STAGE=eval  only run the evaluations;  STAGE=docs  only rebuild the tables and figures from OUT_DIR
#   BLOCKS=list with STAGE=docs: only these blocks of docs/RESULTS.md (fig6, fig7, fig8, bezier, beyond, mixture,
#               mixture-past, changing, gate-weights, curves), the others kept as they are
#   SPAWN=N     another spawn seed for every evaluation (with STAGE=eval only; default 61)
#   PARTS=list  the evaluations to run, in this order (default all): courses, pastcourses, fig6, traces, beyond,
#               bezier, generalist, changing; several processes given different parts share the work
#   changing    changing terrain: two grids of random 7-kind courses (terrain-gen --random-courses, nine segments of
#               4-6 m): Table II's levels (10 x 6 courses, terrain seed 6301, 3 episodes a course) and levels 11-16 of
#               share/terrains/extended.csv (6 x 6, seed 6311, 5 a course), each from spawn seeds 61 and 62 (this
#               part runs both itself, whatever SPAWN says): 360 episodes a controller on each. The controllers:
#               the mixture, the mixture with REFIT_SELECTOR and the gate GATE when those files exist, the oracle
#               and every single policy, the student among them (scripts/mixture.sh's course_runs); the gate and the
#               student also on each kind's Fig. 6 grid. Its own settings:
#     GATE=file            the soft gate (default share/policies/gate.gate)
#     REFIT_SELECTOR=file  the refitted selector (default share/policies/terrain-courses.selector)
#     THREADS=n            --threads n for its runs (default: the programs' default)
#     STUDENT_PER_TILE=n   the student's episodes a tile on the Fig. 6 grids (default the experts' 50)
#     CHANGING_EPISODES=n  episodes a course on both grids instead of 3 and 5, and CHANGING_TILES=list only those
#                          courses (rollout --tiles) on both: a smoke test, into another OUT_DIR (files are reused)
# On 2 cores (AMD EPYC) the evaluations take about an hour of CPU time, changing half an hour more; the tables and
# figures a minute. changing's step records (the mixtures' and the gate's) take about 1 MB an episode.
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
# shellcheck source=mixture.sh
. "$ROOT/scripts/mixture.sh"  # and scripts/kinds.sh: the kinds, kind_flags, the courses

# Seeds no training run, selector fit or earlier evaluation used (training grids 1-7, their evaluation grids
# 1001-1007, the selector 1-4, docs/experts.md 4242-4248 and 5001, docs/selector.md's courses 20-22 and 40-45,
# bench/selector/pick.sh's validation courses 7201-7203 and 7211-7213):
# grids 6100 + k, past-the-paper grids 6120 + k, courses 6201-6203, past-the-paper courses 6211-6213, spawn points 61;
# the changing-terrain grids 6301 and 6311, spawn points 61 and 62 (scripts/selector-refit.sh's course grids are
# 9101-9103 and 9901 by default, scripts/train-gate.sh's 8101).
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
part() { [[ ",${PARTS:-courses,pastcourses,fig6,traces,beyond,bezier,generalist,changing}," == *",$1,"* ]]; }

# changing: the controllers on the two grids of random courses, from spawn seeds 61 and 62 (header comment).
# Writes OUT/changing-SET.mp and OUT/changing-SET-sSEED-{moe,moe-refit,gate,oracle,single-POLICY}.rollout (the
# student among the single policies), and OUT/fig6-KIND-{gate,student}.rollout.
changing() {
  local gate=${GATE:-$ROOT/share/policies/gate.gate}
  local refit=${REFIT_SELECTOR:-$ROOT/share/policies/terrain-courses.selector}
  local opts=()
  [ -f "$refit" ] && opts+=(--refit "$refit")
  [ -f "$gate" ] && opts+=(--gate "$gate")
  [ -n "${THREADS:-}" ] && opts+=(--threads "$THREADS")
  [ -n "${CHANGING_TILES:-}" ] && opts+=(--tiles "$CHANGING_TILES")
  run_once "$OUT/changing-table2.mp" terrain-gen --random-courses --rows 10 --cols 6 --segments 9 --segment-length 4,6 \
    --seed 6301 -o "$OUT/changing-table2.mp"
  run_once "$OUT/changing-past.mp" terrain-gen --random-courses --levels "$ROOT/share/terrains/extended.csv" \
    --first-level 11 --rows 6 --cols 6 --segments 9 --segment-length 4,6 --seed 6311 -o "$OUT/changing-past.mp"
  # The gate on each kind's own grid, as Fig. 6's experts (it must not lose to them there).
  local kind
  [ -f "$gate" ] && for kind in "${KINDS7[@]}"; do
    run_once "$OUT/fig6-$kind-gate.rollout" moe-run --gate "$gate" --terrain "$OUT/grid-$kind.mp" \
      --episodes-per-tile "$PER_TILE" --seed "$SPAWN" --summary-only ${THREADS:+--threads "$THREADS"} \
      -o "$OUT/fig6-$kind-gate.rollout"
  done
  # The student on each kind's own grid too (it must not lose to the experts there either).
  [ -f "$ROOT/share/policies/student.policy" ] && for kind in "${KINDS7[@]}"; do
    run_once "$OUT/fig6-$kind-student.rollout" rollout --policy "$ROOT/share/policies/student.policy" \
      --terrain "$OUT/grid-$kind.mp" --episodes-per-tile "${STUDENT_PER_TILE:-$PER_TILE}" --seed "$SPAWN" \
      --summary-only ${THREADS:+--threads "$THREADS"} -o "$OUT/fig6-$kind-student.rollout"
  done
  local seed
  for seed in 61 62; do
    echo "results: changing, spawn seed $seed ($(date -u +%T))" >&2
    course_runs "$OUT" "changing-table2-s$seed" "${CHANGING_EPISODES:-3}" "$seed" --terrain "$OUT/changing-table2.mp" \
      "${opts[@]}"
    course_runs "$OUT" "changing-past-s$seed" "${CHANGING_EPISODES:-5}" "$seed" --terrain "$OUT/changing-past.mp" \
      "${opts[@]}"
  done
}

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
  # The same against each other on three courses past the paper (scripts/kinds.sh's PAST_COURSES).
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
  # Changing terrain: the mixtures, the gate, the oracle and every single policy on fresh random courses.
  if part changing; then changing; fi
  return 0
}

case "$STAGE" in
  eval) evaluate ;;
  docs) "$ROOT/scripts/results_docs.py" "$ROOT" "$OUT" ;;
  all) evaluate; "$ROOT/scripts/results_docs.py" "$ROOT" "$OUT" ;;
  *) echo "results.sh: STAGE must be eval, docs or all, got '$STAGE'" >&2; exit 2 ;;
esac
