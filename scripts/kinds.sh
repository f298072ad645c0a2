#!/usr/bin/env bash
# shellcheck disable=SC2034  # every array here is for the scripts that source it
# Sourced by every script that names terrain kinds or courses (scripts/ and bench/): the seven kinds, terrain-gen's
# flags for each, and the mixed courses docs/RESULTS.md reports. The one place these are listed.

# The seven terrain kinds, in the order every table uses.
KINDS7=(flat stairs-up stairs-down slope-up slope-down rough-up rough-down)

# The ascending kinds, the ones with levels past Table II (share/terrains/beyond.csv, extended.csv's 11-20).
ASCENDING=(stairs-up slope-up rough-up)

# kind_flags KIND prints terrain-gen's flags for one of the seven kinds, or exits 2 naming the unknown kind.
kind_flags() {
  case "$1" in
    flat) echo "--type flat" ;;
    stairs-up|stairs-down|slope-up|slope-down|rough-up|rough-down) echo "--type ${1%-*} --direction ${1##*-}" ;;
    *) echo "$(basename "$0"): unknown kind '$1'" >&2; exit 2 ;;
  esac
}

# other_kinds KIND prints the six other kinds as a comma list, for terrain-gen --approach.
other_kinds() {
  printf '%s\n' "${KINDS7[@]}" | grep -vx "$1" | paste -sd,
}

# all_kinds prints the seven kinds as a comma list (the "all" of scripts/train-kinds.sh, bench/experts/matrix.sh).
all_kinds() {
  printf '%s\n' "${KINDS7[@]}" | paste -sd,
}

# The three mixed courses of all seven kinds (terrain-gen(1) --course) that docs/RESULTS.md reports (terrain seeds
# 6201-6203), that make demo runs the first of, and that bench/selector/pick.sh validates selector fits on (seeds
# 7201-7203).
COURSES=("flat@2,stairs-up:6@5,flat@2,slope-up:6@6,rough-up:5@6,flat@2,stairs-down:6@5,slope-down:6@6,rough-down:5@6,flat@2"
         "flat@2,slope-down:8@6,stairs-up:8@5,flat@2,rough-down:7@6,slope-up:8@6,stairs-down:8@5,flat@2,rough-up:7@6,flat@2"
         "flat@2,rough-up:9@6,stairs-down:4@5,flat@2,slope-up:10@6,slope-down:10@6,stairs-up:4@5,flat@2,rough-down:9@6,flat@2")

# Three courses of the same shapes past the paper (share/terrains/extended.csv, terrain seeds 6211-6213 in
# docs/RESULTS.md): every climb past Table II (level 14: 12 cm steps; level 16: smooth and rough slopes of 26
# degrees) and every descent at its top (level 10), where a climbing specialist and the all-rounders part.
PAST_COURSE_LEVELS=share/terrains/extended.csv
PAST_COURSES=("flat@2,stairs-up:14@5,flat@2,slope-up:16@6,rough-up:16@6,flat@2,stairs-down:10@5,slope-down:10@6,rough-down:10@6,flat@2"
              "flat@2,slope-down:10@6,stairs-up:14@5,flat@2,rough-down:10@6,slope-up:16@6,stairs-down:10@5,flat@2,rough-up:16@6,flat@2"
              "flat@2,rough-up:16@6,stairs-down:10@5,flat@2,slope-up:16@6,slope-down:10@6,stairs-up:14@5,flat@2,rough-down:10@6,flat@2")

# The short courses of four kinds that bench/selector/courses.sh runs and bench/selector/junctions.py reads
# (terrain seeds 20-22), then two of six kinds near the top of Table II, where one policy for all should find it
# hardest.
SELECTOR_COURSES=("flat@2,stairs-up:5,flat@2,slope-up:6@6,stairs-down:4"
                  "flat@2,slope-up:4@5,stairs-down:5,flat@2,stairs-up:6"
                  "flat@2,rough-down:5@6,flat@2,stairs-up:4,stairs-down:4"
                  "flat@2,stairs-up:9@5,slope-down:9@5,stairs-down:9@5,rough-up:9@5,slope-up:9@5,rough-down:9@5"
                  "flat@2,rough-down:10@5,stairs-up:10@5,slope-up:10@5,stairs-down:10@5,rough-up:10@5,slope-down:10@5")

# The training courses of bench/selector/course-histories.sh (terrain seeds 40-45).
HISTORY_COURSES=("flat@3,stairs-up:7,slope-up:5@5,flat@2,rough-down:6@5"
                 "flat@2,stairs-down:6,flat@3,rough-up:5@5,slope-down:4@5"
                 "flat@2,slope-down:6@6,stairs-up:3,flat@2,stairs-down:8"
                 "flat@2,rough-up:8@6,flat@2,slope-up:8@5,stairs-down:3"
                 "flat@2,stairs-up:9,stairs-down:9,flat@2,slope-up:3@5"
                 "flat@2,rough-down:3@5,slope-down:9@5,flat@3,stairs-up:2")

# training_grids DIR ROWS COURSE_SEED [KIND...]: the training ground of the gate and the student, made where missing:
# DIR/courses.mp (random courses, 20 a level over ROWS levels of share/terrains/extended.csv) and each KIND's own
# grid DIR/train-KIND.mp (10 levels x 4, seed 1, as its expert's). DIR relative to the tree, from its root. Sets
# TRAIN_TERRAINS (ppo-train's -t flags) and TRAIN_GRID_COMMANDS (each grid's terrain-gen command line, for the
# record); an unknown KIND exits 2 naming it.
training_grids() {
  local dir=$1 rows=$2 seed=$3 k
  shift 3
  for k in "$@"; do kind_flags "$k" > /dev/null; done
  TRAIN_TERRAINS=() TRAIN_GRID_COMMANDS=()
  _training_grid "$dir/courses.mp" --random-courses --levels share/terrains/extended.csv --rows "$rows" --cols 20 \
    --seed "$seed"
  # shellcheck disable=SC2046
  for k in "$@"; do _training_grid "$dir/train-$k.mp" $(kind_flags "$k") --rows 10 --cols 4 --seed 1; done
}
_training_grid() {  # FILE FLAGS...: one grid of training_grids
  local file=$1; shift
  [ -f "$file" ] || terrain-gen "$@" -o "$file"
  TRAIN_GRID_COMMANDS+=("$(printf '%q ' terrain-gen "$@" -o "$file")")
  TRAIN_TERRAINS+=(-t "$file")
}
