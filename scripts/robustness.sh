#!/usr/bin/env bash
# The robustness table of docs/robustness.md: shipped controllers on Table II grids (each expert on its own kind's,
# scripts/results.sh's Fig. 6 grids) clean, under each perturbation of the real robot alone (rollout's perturbation
# flags: latency, sensor noise, motor errors, pushes, payload, joint friction) and under all of them together;
# the climber on the stairs-up grid; the controllers for changing terrain (the student, the generalist, the soft
# gate and the paper's mixture) on random mixed courses. Every run is seeded, so the same shipped files give the
# same bytes; resumable: the records in OUT_DIR are kept and reused.
# Usage: scripts/robustness.sh [BUILD_DIR [OUT_DIR]]   (defaults build, out/robustness)
#   STAGE=eval  only run the evaluations;  STAGE=docs  only write the table from OUT_DIR;  default both
#   EXPERTS=list     the experts, each on its own kind's grid (default: the seven kinds, scripts/kinds.sh); EXPERTS= none
#   CONDITIONS=list  the columns (default: all of them, in the order below)
#   PER_TILE=n       episodes a tile (default 10: 10 levels x 2 tiles x 10 = 200 episodes a cell)
#   CLIMBER=0        leave out the climber (climber.policy on the stairs-up grid)
#   COURSE_ROWS=list the controllers on the changing-terrain courses of docs/RESULTS.md (10 x 6 random courses of
#                    Table II's levels, terrain seed 6301, 120 s episodes), COURSE_EPISODES=n a course (default 3:
#                    180 a cell); default: student generalist gate mixture (the mixture: terrain.selector over the
#                    seven experts of POLICY_DIR, as scripts/mixture.sh runs it); mixture-refit, the same with
#                    terrain-courses.selector and its hand-over settings (REFIT_MOE_FLAGS); COURSE_ROWS= leaves them out
#   POLICY_DIR=dir   where the controllers' files are (KIND.policy, climber.policy, student.policy,
#                    generalist.policy, gate.gate; default share/policies): a candidate's table before it ships;
#                    a row whose file POLICY_DIR lacks is left out, and so is the mixture unless all seven experts
#                    are there
#   LEVELS=file      another difficulty table for the experts' grids (terrain-gen --levels), e.g.
#                    share/terrains/go2w-levels.csv for share/policies/go2w (each policy drives the robot it names)
#   THREADS=n        rollout --threads (default: every core)
#   DOC=file         the page whose table block (between <!-- robustness:BLOCK --> and <!-- /robustness:BLOCK -->)
#                    STAGE=docs rewrites (default docs/robustness.md); the table also goes to OUT_DIR/table.md
#   BLOCK=name       that block's name (default table; docs/robustness.md's fine-tuned experts: robust)
# On one core of an AMD EPYC a cell of 100 episodes takes 2-5 s of CPU for an expert (10 s under every perturbation
# at once) and 28 s for 120 of the student's course episodes; the whole table 19 minutes (docs/robustness.md).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
OUT="${2:-$ROOT/out/robustness}"
STAGE="${STAGE:-all}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
export PATH="$BUILD/bin:$PATH"
# shellcheck source=mixture.sh
. "$ROOT/scripts/mixture.sh"

# The grids and spawn seed of scripts/results.sh (Fig. 6: terrain seed 6100 + the kind's index, spawn points 61).
GRID_SEED=6100
SPAWN=61
PER_TILE="${PER_TILE:-10}"
POLICY_DIR="$(cd "${POLICY_DIR:-$ROOT/share/policies}" && pwd)"
read -r -a EXPERT_LIST <<< "${EXPERTS-${KINDS7[*]}}"
read -r -a COURSE_LIST <<< "${COURSE_ROWS-student generalist gate mixture}"
for row in "${COURSE_LIST[@]}"; do
  case "$row" in
    student|generalist|gate|mixture|mixture-refit) ;;
    *) echo "robustness.sh: COURSE_ROWS: unknown controller '$row' (expected student, generalist, gate, mixture," \
         "mixture-refit)" >&2
       exit 2 ;;
  esac
done

# Each condition's rollout flags: one perturbation of the real robot at a time, then all of them (with the pushes
# as impulses; pushes-set are legged_gym's, which set the base's velocity instead, for comparison).
condition_flags() {
  case "$1" in
    clean) ;;
    latency) echo "--latency-max 0.02 --action-lag-max 0.3" ;;
    sensors) echo "--obs-noise true --obs-noise-gaussian true --imu-gyro-bias 0.1 --imu-tilt-bias 0.05" ;;
    motors) echo "--motor-strength-error 0.15 --kp-error 0.15 --kd-error 0.15" ;;
    pushes) echo "--push-robots true --push-impulse true --push-interval 2 --push-max-vel 0.5" ;;
    pushes-set) echo "--push-robots true --push-interval 2 --push-max-vel 0.5" ;;  # legged_gym's: sets the velocity
    payload) echo "--added-mass-range 0.5,1.5" ;;
    friction) echo "--joint-friction-max 0.2 --joint-damping-max 0.01" ;;
    all) local c; for c in latency sensors motors pushes payload friction; do condition_flags "$c"; done | paste -sd' ' ;;
    *) echo "robustness.sh: unknown condition '$1'" >&2; exit 2 ;;
  esac
}
ALL_CONDITIONS=(clean latency sensors motors pushes pushes-set payload friction all)
read -r -a CONDITION_LIST <<< "${CONDITIONS:-${ALL_CONDITIONS[*]}}"
for c in "${CONDITION_LIST[@]}"; do condition_flags "$c" > /dev/null; done

# run_once FILE CMD...: runs CMD (which writes FILE atomically) unless FILE exists, and logs its CPU time.
run_once() {
  local file=$1; shift
  [ -f "$file" ] && return 0
  local start=$SECONDS
  "$@"
  echo "robustness: $(basename "$file"): $((SECONDS - start)) s ($(date -u +%T))" >&2
}

# index_of KIND: the kind's place in KINDS7 (its grid's seed).
index_of() {
  local i
  for i in "${!KINDS7[@]}"; do [ "${KINDS7[$i]}" = "$1" ] && { echo "$i"; return 0; }; done
  echo "robustness.sh: unknown kind '$1'" >&2; exit 2
}

# has_row ROW: whether POLICY_DIR holds what the row runs (for the mixture, all seven experts).
has_row() {
  local k
  case "$1" in
    gate) [ -f "$POLICY_DIR/gate.gate" ] ;;
    mixture|mixture-refit) for k in "${KINDS7[@]}"; do [ -f "$POLICY_DIR/$k.policy" ] || return 1; done ;;
    *) [ -f "$POLICY_DIR/$1.policy" ] ;;
  esac
}

# course_command ROW: the program and options that run ROW on the courses (rollout, or moe-run for the gate and
# the mixture).
course_command() {
  case "$1" in
    gate) echo moe-run --gate "$POLICY_DIR/gate.gate" ;;
    mixture)
      echo moe-run --selector "$ROOT/share/policies/terrain.selector" --default-expert "$MIXTURE_DEFAULT" \
        $(expert_flags "$POLICY_DIR") ;;
    mixture-refit)
      echo moe-run --selector "$ROOT/share/policies/terrain-courses.selector" --default-expert "$MIXTURE_DEFAULT" \
        "${REFIT_MOE_FLAGS[@]}" $(expert_flags "$POLICY_DIR") ;;
    *) echo rollout --policy "$POLICY_DIR/$1.policy" ;;
  esac
}

evaluate() {
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2
  local kind cond row
  local grid_rows=("${EXPERT_LIST[@]}")
  [ "${CLIMBER:-1}" = 1 ] && [ -f "$POLICY_DIR/climber.policy" ] && grid_rows+=(climber)
  for row in "${grid_rows[@]}"; do
    kind=$(grid_kind "$row")
    # shellcheck disable=SC2046
    run_once "$OUT/grid-$kind.mp" terrain-gen $(kind_flags "$kind") ${LEVELS:+--levels "$LEVELS"} --rows 10 --cols 2 \
      --seed $((GRID_SEED + $(index_of "$kind"))) -o "$OUT/grid-$kind.mp"
    for cond in "${CONDITION_LIST[@]}"; do
      # shellcheck disable=SC2046
      run_once "$OUT/$row-$cond.rollout" rollout --policy "$POLICY_DIR/$row.policy" \
        --terrain "$OUT/grid-$kind.mp" --episodes-per-tile "$PER_TILE" --seed "$SPAWN" --summary-only \
        ${THREADS:+--threads "$THREADS"} $(condition_flags "$cond") -o "$OUT/$row-$cond.rollout"
    done
  done
  [ "${#COURSE_LIST[@]}" -gt 0 ] && run_once "$OUT/courses.mp" terrain-gen --random-courses --rows 10 --cols 6 \
    --segments 9 --segment-length 4,6 --seed 6301 -o "$OUT/courses.mp"
  for row in "${COURSE_LIST[@]}"; do
    if ! has_row "$row"; then
      echo "robustness: $row: not in $POLICY_DIR, left out" >&2
      continue
    fi
    for cond in "${CONDITION_LIST[@]}"; do
      # shellcheck disable=SC2046
      run_once "$OUT/$row-$cond.rollout" $(course_command "$row") \
        --terrain "$OUT/courses.mp" --episodes-per-tile "${COURSE_EPISODES:-3}" --episode-length 120 --seed "$SPAWN" \
        --summary-only ${THREADS:+--threads "$THREADS"} $(condition_flags "$cond") -o "$OUT/$row-$cond.rollout"
    done
  done
}

# grid_kind ROW: the kind whose grid a grid row runs on (the climber: stairs-up's).
grid_kind() { if [ "$1" = climber ]; then echo stairs-up; else echo "$1"; fi; }

# success FILE: "rate low high episodes" from metrics success (the 95 % Wilson interval).
success() {
  metrics success "$1" --by controller -f csv |
    python3 -c 'import csv, sys; r = next(csv.DictReader(sys.stdin)); print(r["success_rate"], r["ci95_low"], r["ci95_high"], r["episodes"])'
}

# The table: one row a controller, one column a condition, success % (95 % interval); a cell more than 5 points
# below its row's clean one in bold. Rows or cells without records say so.
table() {
  local rows=() kind cond row
  for kind in "${EXPERT_LIST[@]}"; do rows+=("$kind"); done
  [ "${CLIMBER:-1}" = 1 ] && [ -f "$OUT/climber-clean.rollout" ] && rows+=(climber)
  local courses=0
  for row in "${COURSE_LIST[@]}"; do
    has_row "$row" && { rows+=("$row"); courses=1; }
  done
  local head="| controller (terrain) |" rule="|---|"
  for cond in "${CONDITION_LIST[@]}"; do head+=" $cond |"; rule+="---|"; done
  echo "$head"
  echo "$rule"
  local row
  for row in "${rows[@]}"; do
    local where="$(grid_kind "$row") grid" line clean_rate=""
    [[ " ${COURSE_LIST[*]} " == *" $row "* ]] && where="random courses"
    line="| $row ($where) |"
    for cond in "${CONDITION_LIST[@]}"; do
      local f="$OUT/$row-$cond.rollout"
      if [ ! -f "$f" ]; then line+=" not run |"; continue; fi
      local rate lo hi
      read -r rate lo hi _ < <(success "$f")
      [ "$cond" = clean ] && clean_rate=$rate
      local cell
      cell=$(python3 -c 'import sys; r, l, h = (100 * float(x) for x in sys.argv[1:4]); print(f"{r:.0f} ({l:.0f}-{h:.0f})")' \
        "$rate" "$lo" "$hi")
      if [ -n "$clean_rate" ] && python3 -c 'import sys; sys.exit(0 if 100 * (float(sys.argv[1]) - float(sys.argv[2])) > 5 + 1e-9 else 1)' \
        "$clean_rate" "$rate"; then cell="**$cell**"; fi
      line+=" $cell |"
    done
    echo "$line"
  done
  echo
  local climber_note="" course_note=""
  [[ " ${rows[*]} " == *" climber "* ]] && climber_note="; the climber on stairs-up's"
  [ "$courses" = 1 ] && course_note=", the controllers for changing terrain ${COURSE_EPISODES:-3} a course of the 60 random courses ($((${COURSE_EPISODES:-3} * 60)) a cell)"
  echo "Success in % (95 % Wilson interval, \`metrics success\`): each expert ${PER_TILE} episodes a tile of its kind's 10 x 2" \
    "grid ($((PER_TILE * 20)) a cell$climber_note)$course_note; **bold**: more than 5 points below the row's clean cell."
}

write_docs() {
  table > "$OUT/table.md"
  local doc="${DOC:-$ROOT/docs/robustness.md}"
  [ -f "$doc" ] || { cat "$OUT/table.md"; return 0; }
  python3 - "$doc" "$OUT/table.md" "${BLOCK:-table}" <<'PY'
import re, sys
doc, table, block = sys.argv[1], open(sys.argv[2]).read().strip(), sys.argv[3]
text = open(doc).read()
begin, end = f"<!-- robustness:{block} -->", f"<!-- /robustness:{block} -->"
if begin not in text or end not in text:
    sys.exit(f"robustness.sh: {doc} has no {begin} ... {end} block")
open(doc, "w").write(re.sub(re.escape(begin) + ".*?" + re.escape(end), lambda m: begin + "\n" + table + "\n" + end, text,
                            flags=re.S))
PY
  echo "robustness: the table is in $doc" >&2
}

case "$STAGE" in
  eval) evaluate ;;
  docs) write_docs ;;
  all) evaluate; write_docs ;;
  *) echo "robustness.sh: STAGE must be eval, docs or all, got '$STAGE'" >&2; exit 2 ;;
esac
