#!/usr/bin/env bash
# Trains the student of share/policies/student.md: one policy distilled on random mixed courses (terrain-gen
# --random-courses, rows at the levels of share/terrains/extended.csv) from the seven shipped experts (the expert of
# the kind under each robot labelling the student's own steps) or from the shipped gate, then fine-tuned by PPO on the
# same courses after a critic warm-up with the actor frozen.
# Resumable: run it again after an interruption and each stage continues from its checkpoint in OUT_DIR.
# Usage: scripts/train-student.sh OUT_DIR [SEED] [DISTILL_ITERATIONS] [PPO_ITERATIONS]   (the programs on PATH;
# PPO_ITERATIONS 0: distillation only, as share/policies/student.policy was made)
# Environment: FRAMES and STRIDE (the student's history: FRAMES earlier observations STRIDE control steps apart;
# default 5 and 5, 0.5 s at 50 Hz), HIDDEN (the head's layers, default 256,128,64), WARMUP (critic warm-up
# iterations, default 20), TEACHER (experts: the kinds' experts, the default; gate: the gate file GATE, default
# share/policies/gate.gate), EXPERT_DIR (the experts' folder relative to the tree, default share/policies; folders
# separated by colons are searched in order for each kind, as scripts/train-gate.sh's), ROWS,
# COURSE_SEED and GRIDS (the training ground, as scripts/train-gate.sh's: courses over 10 levels of seed 8101 and the
# stairs-down and rough-down grids by default), EXTRA (more flags for both stages).
# Writes OUT_DIR/courses.mp (and train-KIND.mp for GRIDS), distilled.policy + distill.trainlog, student.policy +
# student.trainlog, command.txt.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:?usage: scripts/train-student.sh OUT_DIR [SEED] [DISTILL_ITERATIONS] [PPO_ITERATIONS]}"
SEED="${2:-1}" DISTILL="${3:-100}" PPO="${4:-200}"
FRAMES="${FRAMES:-5}" STRIDE="${STRIDE:-5}" HIDDEN="${HIDDEN:-256,128,64}" WARMUP="${WARMUP:-20}"
ROWS="${ROWS:-10}" COURSE_SEED="${COURSE_SEED:-8101}"
source "$ROOT/scripts/mixture.sh"
mkdir -p "$OUT"
OUT=$(realpath "$OUT")  # before the cd: OUT_DIR is relative to the caller's directory
GATE=${GATE:-$ROOT/share/policies/gate.gate}  # relative to the caller's directory too
[ "${TEACHER:-experts}" != gate ] || [ -f "$GATE" ] || { echo "train-student.sh: GATE: no gate file '$GATE'" >&2; exit 2; }
GATE=$(realpath "$GATE")
cd "$ROOT"  # the command lines below, as recorded, use paths relative to the tree
out=$(realpath --relative-to="$ROOT" "$OUT")
teachers=()
case "${TEACHER:-experts}" in
  experts) mapfile -t teachers < <(expert_flags "${EXPERT_DIR:-share/policies}" --distill-expert)
           [ "${#teachers[@]}" -eq $((2 * ${#KINDS7[@]})) ] || exit 2 ;;  # expert_flags named the missing file
  gate) teachers=(--distill-gate "$(realpath --relative-to="$ROOT" "$GATE")") ;;
  *) echo "train-student.sh: TEACHER must be experts or gate, not '$TEACHER'" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086  # GRIDS: a list of kinds
training_grids "$out" "$ROWS" "$COURSE_SEED" ${GRIDS-stairs-down rough-down}
distill=(ppo-train --config share/configs/expert.toml "${TRAIN_TERRAINS[@]}" "${teachers[@]}" --student-frames "$FRAMES"
         --student-stride "$STRIDE" --hidden "$HIDDEN" --init-std 0.2 -n "$DISTILL" --seed "$SEED"
         --checkpoint "$out/distill.checkpoint" --checkpoint-every 25 -o "$out/distilled.policy"
         -l "$out/distill.trainlog" ${EXTRA:-})
ppo=(ppo-train --config share/configs/expert.toml "${TRAIN_TERRAINS[@]}" --init-policy "$out/distilled.policy"
     --critic-warmup "$WARMUP" --hidden "$HIDDEN" -n "$PPO" --seed "$SEED" --checkpoint "$out/student.checkpoint"
     --checkpoint-every 25 -o "$out/student.policy" -l "$out/student.trainlog" ${EXTRA:-})
{ printf '%s\n' "${TRAIN_GRID_COMMANDS[@]}"; printf '%q ' "${distill[@]}"; echo
  [ "$PPO" -gt 0 ] && { printf '%q ' "${ppo[@]}"; echo; }; true; } > "$out/command.txt"
# A stage is done when its marker exists: an interrupted stage also writes its policy, so the file alone says nothing.
resume() { [ -f "$1" ] && echo --resume "$1"; true; }
if [ ! -f "$out/distill.done" ]; then
  "${distill[@]}" $(resume "$out/distill.checkpoint")
  touch "$out/distill.done"
fi
[ "$PPO" -gt 0 ] || exit 0
"${ppo[@]}" $(resume "$out/student.checkpoint")
