#!/usr/bin/env bash
# Trains one expert with the shipped settings and evaluates it from random spawn points: the benchmark behind
# docs/BENCHMARKS.md "Experts". Not a test: it takes minutes to hours.
# Usage: bench/train/expert.sh BUILD_DIR TYPE DIRECTION ITERATIONS OUT_DIR [SEED]
#   e.g. bench/train/expert.sh build flat none 150 runs/flat
# Writes OUT_DIR/{train.mp,expert.policy,train.trainlog,train.log,eval.mp,eval.rollout,success*.md,curve.png,command.txt}.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; TYPE="${2:?type}"; DIRECTION="${3:?direction}"; ITERS="${4:?iterations}"
OUT="${5:?output dir}"; SEED="${6:-1}"
BIN="$BUILD/bin"
mkdir -p "$OUT"
dir=(); [ "$TYPE" = flat ] || dir=(--direction "$DIRECTION")
# Training grid: the ten difficulty rows, four tiles each; evaluation: a fresh grid with another seed.
"$BIN/terrain-gen" --type "$TYPE" "${dir[@]}" --rows 10 --cols 4 --seed "$SEED" -o "$OUT/train.mp"
"$BIN/terrain-gen" --type "$TYPE" "${dir[@]}" --rows 10 --cols 2 --seed $((SEED + 1000)) -o "$OUT/eval.mp"
cmd=("$BIN/ppo-train" --config "$ROOT/share/configs/expert.toml" -t "$OUT/train.mp" -o "$OUT/expert.policy"
     -l "$OUT/train.trainlog" -n "$ITERS" --seed "$SEED" --threads 0 --checkpoint "$OUT/train.ckpt")
printf '%q ' "${cmd[@]}" | sed "s|$ROOT/||g; s|$BUILD/bin/||g" > "$OUT/command.txt"; echo >> "$OUT/command.txt"
start=$(date +%s)
"${cmd[@]}" 2> "$OUT/train.log"
end=$(date +%s)
echo "wall_s=$((end - start))" >> "$OUT/command.txt"
# 20 episodes on each of the 20 evaluation tiles (400), spawn points drawn from the strip with seed 7.
"$BIN/rollout" --policy "$OUT/expert.policy" --terrain "$OUT/eval.mp" --episodes-per-tile 20 --seed 7 \
  --summary-only -o "$OUT/eval.rollout"
"$BIN/metrics" success "$OUT/eval.rollout" --format md --by controller,terrain > "$OUT/success.md"
"$BIN/metrics" success "$OUT/eval.rollout" --by level --format md > "$OUT/success_by_level.md"
"$BIN/metrics" curve "$OUT/train.trainlog" --fields success_rate,mean_level --plot "$OUT/curve.png" \
  > "$OUT/curve.txt"
cat "$OUT/success.md"
