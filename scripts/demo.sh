#!/usr/bin/env bash
# The main job on shipped defaults: the soft gate over the seven kinds' experts (share/policies/gate.gate, when it
# ships), the student distilled from it (share/policies/student.policy, when it ships) and the mixture of experts (the experts and terrain.selector) crossing a mixed course of all seven kinds,
# against the oracle, the best single policy and the generalist, saying which crossed best; the plots and the 3-D
# replay show the gate's crossing (the mixture's without a gate); then the other stages briefly. Under two minutes
# on 2 cores after the build.
# DEMO_OUT (default out/demo), DEMO_EPISODES (episodes on the course per controller, default 20),
# DEMO_GRID_EPISODES (the mixture's episodes per tile on each kind's grid, 2 tiles a level; default 1, 0: none; the
# plot says it is a sketch and points to docs/RESULTS.md's Fig. 6),
# DEMO_OTHER=0 skips the other stages.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
out=${DEMO_OUT:-out/demo}
n=${DEMO_EPISODES:-20}
grid_n=${DEMO_GRID_EPISODES:-1}
mkdir -p "$out"
step() { printf '\n== %s\n' "$*" >&2; }
# shellcheck source=mixture.sh
. scripts/mixture.sh  # and scripts/kinds.sh: the kinds, kind_flags, the courses

# The default course: docs/RESULTS.md's course 1 (same terrain seed and spawn seed), about 47 m.
course=${DEMO_COURSE:-${COURSES[0]}}
step "the mixture of experts on a mixed course of all seven kinds: $course"
terrain-gen --course "$course" --seed 6201 -o "$out/course.mp" --preview "$out/course.png"
rm -f "$out"/course-*.rollout  # a new run, not a resumed one: the table must come from this run's records
gate=share/policies/gate.gate
gate_flags=()
[ -f "$gate" ] && gate_flags=(--gate "$gate")
course_runs "$out" course "$n" 61 "${gate_flags[@]}"
best=$(best_single "$out" course)
files=() labels=()
if [ -f "$out/course-gate.rollout" ]; then files+=("$out/course-gate.rollout"); labels+=(-l gate); fi
if [ -f "$out/course-single-student.rollout" ]; then files+=("$out/course-single-student.rollout"); labels+=(-l student); fi
files+=("$out/course-moe.rollout" "$out/course-oracle.rollout" "$out/course-single-$best.rollout")
labels+=(-l mixture -l oracle -l "best single ($best)")
if [ -f "$out/course-single-generalist.rollout" ]; then
  files+=("$out/course-single-generalist.rollout"); labels+=(-l generalist)
fi
metrics summary "${files[@]}" "${labels[@]}" -f csv > "$out/results.csv"
metrics summary "${files[@]}" "${labels[@]}" -f md > "$out/results.md"
# Which records each row was computed from, for anyone (and tests/e2e/demo.bats) checking the table.
for i in "${!files[@]}"; do echo "${labels[$((2 * i + 1))]},$(basename "${files[$i]}")"; done > "$out/results-records.csv"
echo >&2
echo "${gate_flags[*]:+The soft gate over the seven experts ($gate), }$([ -f "$out/course-single-student.rollout" ] && echo "the student (share/policies/student.policy), ")the mixture (shipped selector and experts), its oracle"
echo "(the true kind's expert), the best single shipped policy on this course and the generalist: $n episodes each,"
echo "terrain seed 6201, spawn seed 61."
metrics summary "${files[@]}" "${labels[@]}"
echo "success_rate with its 95 % interval (ci95_low-ci95_high); selection: steps on which the acting expert (the gate's"
echo "heaviest) is the true kind's, mean delay from a change of terrain to the right expert (s), changes of it per episode."
# Which crossed best: the most successes, the first row on a tie.
awk -F, 'NR > 1 && $3 + 0 > best { best = $3 + 0; name = $1; rate = $4 } NR == 2 { best = $3 + 0; name = $1; rate = $4 }
  END { printf "Best on this course: %s (%.0f %% success).\n", name, 100 * rate }' "$out/results.csv"
main="$out/course-moe.rollout"
[ -f "$out/course-gate.rollout" ] && main="$out/course-gate.rollout"

step "plots: $out/selection.png (the acting expert against the true kind), $out/crossing.png (side view),"
echo "and $out/replay.html: that crossing in 3-D, in any web browser, offline (metrics replay)"
metrics selection "$main" -e 0 --plot "$out/selection.png" > /dev/null
metrics path "$main" -e 0 -t "$out/course.mp" --plot "$out/crossing.png" > /dev/null
metrics replay "$main" -e 0 -t "$out/course.mp" -o "$out/replay.html"

if [ "$grid_n" -gt 0 ]; then
  step "the mixture on each kind's grid (Table II levels 1-10, 2 tiles a level), a sketch: $out/success-by-level.png"
  experts=()
  mapfile -t experts < <(expert_flags)
  grids=()
  for i in "${!KINDS7[@]}"; do
    kind=${KINDS7[$i]}
    # shellcheck disable=SC2046
    terrain-gen $(kind_flags "$kind") --rows 10 --cols 2 --seed $((6100 + i)) -o "$out/grid-$kind.mp"
    moe-run --selector share/policies/terrain.selector "${experts[@]}" --default-expert "$MIXTURE_DEFAULT" \
      --terrain "$out/grid-$kind.mp" --episodes-per-tile "$grid_n" --seed 61 --summary-only -o "$out/grid-$kind-moe.rollout"
    grids+=("$out/grid-$kind-moe.rollout")
  done
  # 2 x DEMO_GRID_EPISODES episodes a level: a sketch (intervals of 34-100 % at 2), labelled as one on the plot; the
  # measured figure, 100 episodes a level, is docs/RESULTS.md's Fig. 6.
  sketch="mixture: a sketch, $((2 * grid_n)) episodes a level (measured: docs/RESULTS.md, Fig. 6)"
  labels=(); for _ in "${grids[@]}"; do labels+=(-l "$sketch"); done
  metrics success "${grids[@]}" "${labels[@]}" --by controller,terrain,direction,level \
    --plot "$out/success-by-level.png" > /dev/null
  metrics success "${grids[@]}" --by terrain,direction >&2
fi

if [ "${DEMO_OTHER:-1}" = 1 ]; then
  step "the other stages, briefly: terrain-gen grids with previews, wheely-sim, the Bezier baseline, ppo-train"
  terrain-gen --type stairs --direction up --rows 10 --cols 2 --seed 1 -o "$out/stairs-up.mp" --preview "$out/stairs-up.png"
  terrain-gen --type flat --rows 1 --cols 1 -o "$out/flat.mp"
  wheely-sim --terrain "$out/flat.mp" --mode drive --wheel-speed 10 --duration 5 --json | tail -n 2 | head -n 1 | cut -c1-200 >&2
  rollout --controller bezier --terrain "$out/stairs-up.mp" --tiles 4,8 --episode-length 120 \
    --summary-only -o "$out/bezier.rollout"
  metrics success "$out/bezier.rollout" --by controller,level >&2
  terrain-gen --type flat --rows 1 --cols 4 --tile-size 4 -o "$out/flat-small.mp"
  ppo-train --config share/configs/expert.toml -t "$out/flat-small.mp" -o "$out/demo.policy" \
    -l "$out/demo-train.trainlog" -n 3 --num-envs 32 --episode-length 20 --seed 1 2> /dev/null
  metrics curve "$out/demo-train.trainlog" --plot "$out/demo-curve.png" >&2
fi

step "done: the table in $out/results.md (the records it counts: $out/results-records.csv), plots $out/*.png"
