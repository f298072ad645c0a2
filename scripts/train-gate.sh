#!/usr/bin/env bash
# Trains the soft gate over the seven shipped experts on random mixed courses (terrain-gen --random-courses, rows at
# the levels of share/terrains/extended.csv) beside the descents' own grids: the recipe of share/policies/gate.md.
# Resumable: run it again after an interruption and it continues from OUT_DIR/checkpoint.
# Usage: scripts/train-gate.sh OUT_DIR [SEED] [ITERATIONS]   (the programs on PATH; run from anywhere)
# Environment: FRAMES and STRIDE (the gate's history: FRAMES earlier observations STRIDE control steps apart;
# default 5 and 5, 0.5 s at 50 Hz), HIDDEN (the gate's layers, default 128,64), ROWS (the courses' levels, default
# 10: Table II's), COURSE_SEED (the courses' seed, default 8101), GRIDS (kinds whose own training grids, 10 levels x 4
# of seed 1 as their experts', join the courses, the robots spread evenly over the grids, each with its own
# curriculum; default "stairs-down rough-down", GRIDS= for the courses alone), EXPERT_DIR (the folder of the seven
# KIND.policy experts, relative to the tree; default share/policies, share/policies/robust for the robust gate; folders
# separated by colons are searched in order for each kind, as share/policies/robust:share/policies), LABEL_COEF,
# LABEL_KINDS and LABEL_AFTER (the gate taught to weigh the expert of the kind under each robot on those kinds once it
# is that far onto them: ppo-train's --gate-label-*; default 1, "stairs-up,stairs-down,rough-down" and 0.5 m;
# LABEL_COEF=0 for none), EXTRA (more ppo-train flags).
# Writes OUT_DIR/courses.mp (and OUT_DIR/train-KIND.mp for GRIDS), OUT_DIR/gate.gate, OUT_DIR/train.trainlog,
# OUT_DIR/command.txt.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:?usage: scripts/train-gate.sh OUT_DIR [SEED] [ITERATIONS]}"
SEED="${2:-1}" ITERATIONS="${3:-250}"
FRAMES="${FRAMES:-5}" STRIDE="${STRIDE:-5}" HIDDEN="${HIDDEN:-128,64}" ROWS="${ROWS:-10}" COURSE_SEED="${COURSE_SEED:-8101}"
LABEL_COEF="${LABEL_COEF:-1}" LABEL_KINDS="${LABEL_KINDS:-stairs-up,stairs-down,rough-down}" LABEL_AFTER="${LABEL_AFTER:-0.5}"
source "$ROOT/scripts/mixture.sh"
mkdir -p "$OUT"
OUT=$(realpath "$OUT")  # before the cd: OUT_DIR is relative to the caller's directory
cd "$ROOT"  # the command lines below, as recorded, use paths relative to the tree
rel() { realpath --relative-to="$ROOT" "$1"; }
out=$(rel "$OUT")
mapfile -t experts < <(expert_flags "${EXPERT_DIR:-share/policies}" --gate-expert)
[ "${#experts[@]}" -eq $((2 * ${#KINDS7[@]})) ] || exit 2  # expert_flags named the missing file
# shellcheck disable=SC2086  # GRIDS: a list of kinds
training_grids "$out" "$ROWS" "$COURSE_SEED" ${GRIDS-stairs-down rough-down}
resume=()
[ -f "$out/checkpoint" ] && resume=(--resume "$out/checkpoint")
labels=()
[ "$LABEL_COEF" != 0 ] && labels=(--gate-label-coef "$LABEL_COEF" --gate-label-kinds "$LABEL_KINDS" --gate-label-after "$LABEL_AFTER")
cmd=(ppo-train --config share/configs/expert.toml "${TRAIN_TERRAINS[@]}" "${experts[@]}" --gate-frames "$FRAMES"
     --gate-stride "$STRIDE" --hidden "$HIDDEN" --init-std 0.3 --gate-entropy-coef 0.001 "${labels[@]}" -n "$ITERATIONS"
     --seed "$SEED" --checkpoint "$out/checkpoint" --checkpoint-every 25 -o "$out/gate.gate" -l "$out/train.trainlog"
     ${EXTRA:-})
{ printf '%s\n' "${TRAIN_GRID_COMMANDS[@]}"; printf '%q ' "${cmd[@]}"; echo; } > "$out/command.txt"
"${cmd[@]}" "${resume[@]}"
