#!/usr/bin/env bash
# Junction-trained experts, measured where the mixture falls: each shipped expert fine-tuned on its own kind's
# grid together with a grid of junction tiles (terrain-gen --approach: each tile's first 3 m one of the six other
# kinds), then each on its own kind (bench/experts/matrix.sh OWN=1) and the mixture with them against its oracle
# and every single policy on scripts/results.sh's three courses, from the same course files and spawn seed as
# docs/RESULTS.md's mixture table. The selector and the generalist stay the shipped ones. Not a test: about an
# hour on 2 cores.
# Usage: bench/experts/junctions.sh BUILD_DIR OUT_DIR [ITERATIONS]
#   ITERATIONS per expert (default 150); COURSES_DIR (default out/results): where results.sh left course1-3.mp
#   KINDS (default the seven: a comma list of the shipped experts to fine-tune; the others stay the shipped files)
# Resumable: a finished expert (OUT_DIR/KIND/done) and an existing record are kept.
# Writes OUT_DIR/KIND/ (scripts/train-kinds.sh's run), OUT_DIR/tree/share/policies/ (the experts under the kinds'
# names, the shipped selector and generalist), OUT_DIR/own/ (matrix.sh's), OUT_DIR/courses/ and
# OUT_DIR/courses.md.
set -euo pipefail
SRC="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; OUT="${2:?output dir}"; ITERS="${3:-150}"
COURSES_DIR="${COURSES_DIR:-$SRC/out/results}"
# shellcheck source=../../scripts/kinds.sh
. "$SRC/scripts/kinds.sh"
KINDS="${KINDS:-$(all_kinds)}"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
# The shipped experts' own settings (scripts/train-all.sh): rsl_rl's value clip and learning-rate ceiling.
export EXTRA="--clipped-value-loss true --lr-max 1e-2"
IFS=, read -r -a kinds <<< "$KINDS"
for kind in "${kinds[@]}"; do
  [ -f "$OUT/$kind/done" ] && continue
  JUNCTIONS=1 INIT_POLICY="$SRC/share/policies/$kind.policy" CRITIC_WARMUP=10 \
    "$SRC/scripts/train-kinds.sh" "$BUILD" "$kind" "$ITERS" "$OUT/$kind" 1
  touch "$OUT/$kind/done"
done

# A tree laid out like share/policies/, for the mixture's scripts: junction experts where trained, else shipped.
tree="$OUT/tree/share/policies"
mkdir -p "$tree"
for kind in "${KINDS7[@]}"; do
  rm -f "$tree/$kind.policy"
  if [ -f "$OUT/$kind/done" ]; then cp "$OUT/$kind/expert.policy" "$tree/$kind.policy"
  elif [ -L "$SRC/share/policies/$kind.policy" ]; then ln -s "$(readlink "$SRC/share/policies/$kind.policy")" "$tree/$kind.policy"
  else cp "$SRC/share/policies/$kind.policy" "$tree/$kind.policy"; fi
done
cp "$SRC/share/policies/terrain.selector" "$SRC/share/policies/generalist.policy" "$tree/"

mkdir -p "$OUT/own"
# The seven names, so that stairs-up's junction expert is also measured on the slopes and rough slopes up it serves.
own=(); for kind in "${KINDS7[@]}"; do own+=("$tree/$kind.policy"); done
[ -f "$OUT/own/matrix.md" ] || OWN=1 "$SRC/bench/experts/matrix.sh" "$BUILD" "$OUT/own" "${own[@]}" > /dev/null

export PATH="$BUILD/bin:$PATH"
ROOT="$OUT/tree"
# shellcheck source=../../scripts/mixture.sh
. "$SRC/scripts/mixture.sh"
mkdir -p "$OUT/courses"
records=(); labels=()
for i in 1 2 3; do
  cp -n "$COURSES_DIR/course$i.mp" "$OUT/courses/course$i.mp"
  course_runs "$OUT/courses" "course$i" 40 61
done
for who in moe oracle $(single_policies | cut -d' ' -f1 | sed 's/^/single-/'); do
  for i in 1 2 3; do records+=("$OUT/courses/course$i-$who.rollout"); done
  name=${who#single-}; [ "$who" = moe ] && name=mixture
  for i in 1 2 3; do labels+=(-l "$name"); done
done
metrics summary "${records[@]}" "${labels[@]}" --format md > "$OUT/courses.md"
cat "$OUT/own/matrix.md" "$OUT/courses.md"
