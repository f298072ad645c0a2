# Sourced by scripts/demo.sh and scripts/results.sh: the mixture of experts against single policies on a mixed
# course, from whatever share/policies/ ships (the seven kinds' experts, the generalist, terrain.selector).
# Needs ROOT (the source tree) and the programs on PATH; sources scripts/kinds.sh (the kinds and the courses).

# shellcheck source=kinds.sh
. "$(dirname "${BASH_SOURCE[0]}")/kinds.sh"

# The expert that acts until the selector has a whole window (moe-run --default-expert): rough-down.policy, the
# best all-rounder among the experts (docs/selector.md, "The default expert").
MIXTURE_DEFAULT=rough-down

# The hand-over settings the refitted selector (share/policies/terrain-courses.selector, 0.5 s windows) runs with:
# picked on validation courses (terrain-courses-selector.md), as its short window's probabilities flicker.
REFIT_MOE_FLAGS=(--min-dwell 0.2 --margin 0.4)

# expert_flags [DIRS] [FLAG]: the seven experts' flags, one word a line: FLAG KIND=DIR/KIND.policy for each kind
# (DIRS: share/policies, or folders separated by colons, searched in order for each kind's file, as
# share/policies/robust:share/policies; FLAG: moe-run's --expert, or ppo-train's --gate-expert and --distill-expert);
# a missing file is named on stderr and ends the list, so a caller checks for two words a kind.
expert_flags() {
  local k d found dirs=${1:-$ROOT/share/policies} flag=${2:---expert}
  local -a list
  IFS=: read -r -a list <<< "$dirs"
  for k in "${KINDS7[@]}"; do
    found=""
    for d in "${list[@]}"; do
      [ -f "$d/$k.policy" ] && { found="$d/$k.policy"; break; }
    done
    if [ -z "$found" ]; then
      if [ "${#list[@]}" -eq 1 ]; then echo "$(basename "$0"): no expert file '$dirs/$k.policy'" >&2
      else echo "$(basename "$0"): no expert file '$k.policy' in any of '$dirs'" >&2; fi
      return 1
    fi
    printf -- '%s\n%s\n' "$flag" "$k=$found"
  done
}

# The distinct single policies shipped, one per file (a link such as slope-up.policy -> stairs-up.policy counted
# once, under the name of the file it links to), experts first, generalist last: "NAME PATH" per line.
single_policies() {
  local p seen=" "
  for p in "$ROOT"/share/policies/*.policy; do
    local real name
    real=$(readlink -f "$p")
    name=$(basename "$real" .policy)
    [[ "$seen" == *" $real "* ]] && continue
    seen="$seen$real "
    [ "$name" = generalist ] || [ "$name" = student ] && continue
    echo "$name $real"
  done
  for p in generalist student; do
    [ -f "$ROOT/share/policies/$p.policy" ] && echo "$p $ROOT/share/policies/$p.policy"
  done
  return 0
}

# course_runs DIR NAME EPISODES SEED [OPTION...]: on DIR/NAME.mp, the mixture (with step records, for selection), its
# oracle and every single policy, EPISODES episodes each from spawn seed SEED, 120 s episodes (a course is 4-5 tiles
# long). Writes DIR/NAME-moe.rollout, DIR/NAME-oracle.rollout, DIR/NAME-single-POLICY.rollout; a file that
# exists is kept (rerun to resume). Options (none by default):
#   --terrain FILE    run on FILE instead of DIR/NAME.mp (a grid of courses: EPISODES a course)
#   --refit SELECTOR  also the mixture with SELECTOR (the same flags, step records kept): DIR/NAME-moe-refit.rollout
#   --gate FILE       also the soft gate of FILE (moe-run --gate, step records kept): DIR/NAME-gate.rollout
#   --tiles LIST      only these tiles (courses) of the terrain; --threads N: the runs' --threads
course_runs() {
  local dir=$1 name=$2 n=$3 seed=$4
  shift 4
  local terrain="$dir/$name.mp" refit="" gate="" more=()
  while [ $# -gt 0 ]; do
    case $1 in
      --terrain) terrain=$2 ;;
      --refit) refit=$2 ;;
      --gate) gate=$2 ;;
      --tiles|--threads) more+=("$1" "$2") ;;
      *) echo "course_runs: unknown option '$1'" >&2; return 2 ;;
    esac
    shift 2
  done
  local run=(--terrain "$terrain" --episodes-per-tile "$n" --seed "$seed" --episode-length 120 "${more[@]}")
  local experts
  mapfile -t experts < <(expert_flags)
  [ -f "$dir/$name-moe.rollout" ] || moe-run --selector "$ROOT/share/policies/terrain.selector" "${experts[@]}" \
    --default-expert "$MIXTURE_DEFAULT" "${run[@]}" -o "$dir/$name-moe.rollout"
  [ -z "$refit" ] || [ -f "$dir/$name-moe-refit.rollout" ] || moe-run --selector "$refit" "${experts[@]}" \
    --default-expert "$MIXTURE_DEFAULT" "${REFIT_MOE_FLAGS[@]}" "${run[@]}" -o "$dir/$name-moe-refit.rollout"
  [ -z "$gate" ] || [ -f "$dir/$name-gate.rollout" ] || moe-run --gate "$gate" "${run[@]}" -o "$dir/$name-gate.rollout"
  [ -f "$dir/$name-oracle.rollout" ] || moe-run --oracle "${experts[@]}" --default-expert "$MIXTURE_DEFAULT" "${run[@]}" \
    --summary-only -o "$dir/$name-oracle.rollout"
  local policy file
  while read -r policy file; do
    [ -f "$dir/$name-single-$policy.rollout" ] || rollout --policy "$file" "${run[@]}" --summary-only \
      -o "$dir/$name-single-$policy.rollout"
  done < <(single_policies)
}

# best_single DIR NAME...: the shipped expert (not the generalist) with the most successes over the courses NAME...
# (ties: the first in single_policies' order).
best_single() {
  local dir=$1; shift
  local policy file best="" best_k=-1
  while read -r policy file; do
    [ "$policy" = generalist ] || [ "$policy" = student ] && continue
    local files=() c
    for c in "$@"; do files+=("$dir/$c-single-$policy.rollout"); done
    local k
    k=$(metrics success "${files[@]}" --by controller -f csv | awk -F, 'NR == 2 { print $3 }')
    if [ "$k" -gt "$best_k" ]; then best=$policy; best_k=$k; fi
  done < <(single_policies)
  echo "$best"
}
