#!/usr/bin/env bash
# The paper's selector refitted where it is used: on history windows from random mixed courses of all seven kinds
# with the mixture acting. Each round rolls the mixture (the current selector and the seven shipped experts,
# scripts/mixture.sh's expert_flags and MIXTURE_DEFAULT) out on a fresh grid of random courses (terrain-gen
# --random-courses), writing a history window of WINDOW seconds every HISTORY_EVERY seconds, each labelled with the
# kind under the robot at its newest step; then fits a selector (selector-fit) on every round's windows so far.
# Round 1 runs the shipped selector (share/policies/terrain.selector, moe-run's default settings); round r > 1 runs
# round r-1's fit with MOE_ARGS. docs/experiments/selector-on-courses.md measures it.
#
# Usage: scripts/selector-refit.sh OUT_DIR WINDOW [ROUNDS]   (paths relative to the source tree, the programs on PATH)
#   WINDOW: the selector's window, s (e.g. 0.5, 1, 2, 5); ROUNDS: default 3.
#   Environment: ROWS, COLS (the course grid: levels 1..ROWS; default 10 x 14, every ordered pair of kinds in
#   each row), EPISODES (episodes a tile, default 3), SEED0 (round r's grid is terrain seed SEED0 + r and spawn
#   seed r, default 9100), HISTORY_EVERY (default WINDOW/10, at least 0.2), RATE (selector-fit --rate; default
#   WINDOW/25 rounded to the 0.02 s control step, at most 0.1), FIT_SEED (selector-fit --seed, default 1),
#   FIT_ARGS (more selector-fit flags), MOE_ARGS (moe-run flags for rounds 2.. with the refitted selector, e.g.
#   "--min-dwell 0.2 --margin 0.4"), SELECTOR0 (round 1's selector, default share/policies/terrain.selector),
#   EPISODE_LENGTH (default 60).
# Writes OUT_DIR/course-grid-rR.mp, OUT_DIR/windows-rR.rollout (the mixture's episodes and windows),
# OUT_DIR/round-R.selector and OUT_DIR/round-R.report (selector-fit's report, on its validation episodes),
# OUT_DIR/round-R.success (metrics success of round R's rollout: the mixture with the selector that drove it), and
# OUT_DIR/terrain-courses.selector (the last round's fit). A file that exists is kept: rerun to resume.
#
# Measure mode: scripts/selector-refit.sh --measure OUT_DIR NAME SELECTOR [MOE-RUN FLAGS...]
#   The mixture with SELECTOR (oracle: moe-run --oracle, the true kind's expert) and the flags (e.g. --min-dwell
#   0.2 --margin 0.4) on fresh courses no fit uses, step records kept only until measured. SET=grid (default):
#   terrain-gen --random-courses ROWS x COLS (default 10 x 14) from terrain seed MEASURE_SEED (default 9901), one
#   episode a tile, spawn seed 99, EPISODE_LENGTH (default 60 s) episodes, split by level into levels 1-2 and
#   3-ROWS (1-ROWS alone under 3 rows). SET=courses: scripts/kinds.sh's three
#   COURSES (terrain seeds 6201-6203, as docs/RESULTS.md), COURSE_EPISODES (default 40) episodes each from spawn
#   seed 61, 120 s episodes. Appends to OUT_DIR/measure.csv one row per part: name,set,part,episodes,successes,
#   success_rate,ci95_low,ci95_high,selection_accuracy,switches_per_change,changes,resolved,mean_delay_s,
#   max_delay_s,switches_per_episode,steps (a row already there is kept); a set's figures over its parts are the
#   sums (steps, changes, switches, successes) of the rows.
set -euo pipefail
usage() {
  echo "usage: scripts/selector-refit.sh OUT_DIR WINDOW [ROUNDS] | --measure OUT_DIR NAME SELECTOR [MOE-RUN FLAGS...]" >&2
  exit 2
}
cd "$(dirname "$0")/.."  # the source tree: OUT_DIR and SELECTOR are relative to it
ROOT=.  # scripts/mixture.sh's expert_flags: relative paths
export ROOT
# shellcheck source=scripts/mixture.sh
. scripts/mixture.sh

# measure_part OUT NAME SET PART SELECTOR MOE_FLAGS...: one row of measure.csv from one moe-run.
measure_part() {
  local out=$1 name=$2 set=$3 part=$4 selector=$5
  shift 5
  local csv="$out/measure.csv" roll="$out/measure-$name-$set-$part.rollout"
  [ -f "$csv" ] || echo "name,set,part,episodes,successes,success_rate,ci95_low,ci95_high,selection_accuracy,switches_per_change,changes,resolved,mean_delay_s,max_delay_s,switches_per_episode,steps" > "$csv"
  grep -q "^$name,$set,$part," "$csv" && return 0
  local experts
  mapfile -t experts < <(expert_flags)
  local sel_flags=(--selector "$selector")
  [ "$selector" = oracle ] && sel_flags=(--oracle)
  moe-run "${sel_flags[@]}" "${experts[@]}" --default-expert "$MIXTURE_DEFAULT" --threads 1 "$@" -o "$roll"
  local suc sel
  suc=$(metrics success "$roll" --by controller -f csv | awk -F, 'NR == 2 { print $2 "," $3 "," $4 "," $5 "," $6 }')
  sel=$(metrics selection "$roll" -f csv | awk -F, 'NR == 2 { printf "%s,%.4f,%s,%s,%s,%s,%s,%s", $4, $5 * $2 / $6, $6, $7, $8, $9, $5, $3 }')
  echo "$name,$set,$part,$suc,$sel" >> "$csv"
  rm -f "$roll"
}

if [ "${1:-}" = --measure ]; then
  [ $# -ge 4 ] || usage
  out=$2 name=$3 selector=$4
  shift 4
  case ${SET:-grid} in grid | courses) ;; *) usage ;; esac
  mkdir -p "$out"
  case ${SET:-grid} in
    grid)
      rows=${ROWS:-10}
      grid="$out/measure-grid-${MEASURE_SEED:-9901}.mp"
      [ -f "$grid" ] || terrain-gen --random-courses --rows "$rows" --cols "${COLS:-14}" --seed "${MEASURE_SEED:-9901}" \
        -o "$grid"
      parts=("1-$rows")
      [ "$rows" -ge 3 ] && parts=(1-2 "3-$rows")
      for levels in "${parts[@]}"; do
        measure_part "$out" "$name" "grid${MEASURE_SEED:-9901}" "$levels" "$selector" --terrain "$grid" --levels "$levels" \
          --episodes-per-tile 1 --seed 99 --episode-length "${EPISODE_LENGTH:-60}" "$@"
      done ;;
    courses)
      for i in "${!COURSES[@]}"; do
        c="$out/measure-course$((i + 1)).mp"
        [ -f "$c" ] || terrain-gen --course "${COURSES[$i]}" --seed $((6201 + i)) -o "$c"
        measure_part "$out" "$name" courses "$((i + 1))" "$selector" --terrain "$c" \
          --episodes-per-tile "${COURSE_EPISODES:-40}" --seed 61 --episode-length 120 "$@"
      done ;;
  esac
  exit 0
fi

if [ $# -lt 2 ] || [ $# -gt 3 ]; then usage; fi
out=$1 window=$2 rounds=${3:-3}
rows=${ROWS:-10} cols=${COLS:-14} episodes=${EPISODES:-3} seed0=${SEED0:-9100}
every=${HISTORY_EVERY:-$(awk -v w="$window" 'BEGIN { e = w / 10; printf "%g", e < 0.2 ? 0.2 : e }')} fit_seed=${FIT_SEED:-1} length=${EPISODE_LENGTH:-60}
rate=${RATE:-$(awk -v w="$window" 'BEGIN { r = w / 25; r = int(r / 0.02 + 0.5) * 0.02; if (r < 0.02) r = 0.02;
                                             if (r > 0.1) r = 0.1; printf "%g", r }')}
selector=${SELECTOR0:-share/policies/terrain.selector}
mkdir -p "$out"
mapfile -t experts < <(expert_flags)
echo "window $window s, rate $rate s, $rounds rounds on $rows x $cols course grids, $episodes episodes a tile" >&2
windows=()
for r in $(seq 1 "$rounds"); do
  grid="$out/course-grid-r$r.mp" roll="$out/windows-r$r.rollout" fit="$out/round-$r.selector"
  [ -f "$grid" ] || terrain-gen --random-courses --rows "$rows" --cols "$cols" --seed $((seed0 + r)) -o "$grid"
  moe=()
  # shellcheck disable=SC2206
  [ "$r" -gt 1 ] && moe=(${MOE_ARGS:-})
  if [ ! -f "$roll" ]; then
    echo "round $r: the mixture with $selector on $grid" >&2
    moe-run --selector "$selector" "${experts[@]}" --default-expert "$MIXTURE_DEFAULT" "${moe[@]}" \
      --terrain "$grid" --episodes-per-tile "$episodes" --seed "$r" --episode-length "$length" \
      --history "$window" --history-every "$every" --summary-only --threads 1 -o "$roll"
  fi
  [ -f "$out/round-$r.success" ] || metrics success "$roll" --by controller > "$out/round-$r.success"
  windows+=("$roll")
  if [ ! -f "$fit" ]; then
    echo "round $r: selector-fit on ${windows[*]}" >&2
    # shellcheck disable=SC2086
    selector-fit "${windows[@]}" --rate "$rate" --seed "$fit_seed" --threads 1 ${FIT_ARGS:-} -q -o "$fit" \
      > "$out/round-$r.report.tmp" && mv "$out/round-$r.report.tmp" "$out/round-$r.report"
  fi
  selector=$fit
done
cp "$selector" "$out/terrain-courses.selector.tmp" && mv "$out/terrain-courses.selector.tmp" "$out/terrain-courses.selector"
echo "$out/terrain-courses.selector: round $rounds's fit (window $window s)" >&2
