#!/usr/bin/env bash
# Trains one policy on one or several terrain kinds with the shipped settings, resumably, and evaluates it on each
# kind from random spawn points on fresh grids: the recipe behind the descent experts and the generalist
# (share/policies/*.md). Not a test: it takes minutes to hours.
# Usage: scripts/train-kinds.sh BUILD_DIR KINDS ITERATIONS OUT_DIR [SEED]
#   KINDS: one kind (stairs-down), a comma list (flat,stairs-up), or "all" (the seven kinds)
#   INIT_POLICY=FILE  fine-tune from this policy (ppo-train --init-policy); CRITIC_WARMUP=N (default 10 with it)
#   EXTRA="..."       more ppo-train flags;  EVAL_EPISODES=N per tile (default 10: 200 episodes a kind)
#   ROBOT=FILE        another robot file (ppo-train --robot), e.g. robots/go2w.toml; the default is Wheely's
#   LEVELS=FILE       another difficulty table for every grid (terrain-gen --levels), e.g. share/terrains/beyond.csv
#                     (share/terrains/go2w-levels.csv is Table II scaled to Go2-W)
#   ROWS=N            levels in every grid (default 10; share/terrains/extended.csv has 20)
#   JUNCTIONS=1       each kind also trains on a grid of junction tiles (terrain-gen --approach): 6 columns, each
#                     tile's first 3 m another kind, the six other kinds in turn; evaluation stays on plain grids
#   PAST=1            each kind also trains on a grid of the ten levels past Table II (share/terrains/extended.csv's
#                     levels 11-20, 4 columns), so some of its robots climb past the table while the rest stay on it;
#                     evaluation stays on plain grids
# Run it again with the same arguments to resume from OUT_DIR/train.ckpt (a larger ITERATIONS continues).
# Writes OUT_DIR/{train-KIND.mp,eval-KIND.mp,expert.policy,train.trainlog,train.log,command.txt,eval-KIND.rollout,
# success.md,success_by_level.md}.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; KINDS="${2:?kinds}"; ITERS="${3:?iterations}"; OUT="${4:?output dir}"
SEED="${5:-1}"
BIN="$BUILD/bin"
mkdir -p "$OUT"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2

# shellcheck source=kinds.sh
. "$ROOT/scripts/kinds.sh"
# The tree's files as paths relative to here, so that the policy and its log record the arguments as a user
# would type them (share/configs/expert.toml from the tree's root), not this machine's absolute paths.
CONFIG="$(realpath -m --relative-to=. "$ROOT/share/configs/expert.toml")"
EXTENDED="$(realpath -m --relative-to=. "$ROOT/share/terrains/extended.csv")"
[ "$KINDS" = all ] && KINDS="$(all_kinds)"

IFS=, read -r -a kinds <<< "$KINDS"
levels=(); [ -n "${LEVELS:-}" ] && levels=(--levels "$LEVELS")
terrains=()
k=0
for kind in "${kinds[@]}"; do
  kind_flags "$kind" > /dev/null  # an unknown kind ends the script here, before any training
  # Training grids: the ten (ROWS) levels, four tiles each, seed SEED + k; evaluation grids never share a seed with them.
  # shellcheck disable=SC2046
  "$BIN/terrain-gen" $(kind_flags "$kind") "${levels[@]}" --rows "${ROWS:-10}" --cols 4 --seed $((SEED + k)) -o "$OUT/train-$kind.mp"
  # shellcheck disable=SC2046
  "$BIN/terrain-gen" $(kind_flags "$kind") "${levels[@]}" --rows "${ROWS:-10}" --cols 2 --seed $((SEED + 1000 + k)) -o "$OUT/eval-$kind.mp"
  terrains+=(-t "$OUT/train-$kind.mp")
  if [ -n "${JUNCTIONS:-}" ]; then
    # shellcheck disable=SC2046
    "$BIN/terrain-gen" $(kind_flags "$kind") "${levels[@]}" --rows "${ROWS:-10}" --cols 6 --approach "$(other_kinds "$kind")" \
      --seed $((SEED + 100 + k)) -o "$OUT/train-$kind-junctions.mp"
    terrains+=(-t "$OUT/train-$kind-junctions.mp")
  fi
  if [ -n "${PAST:-}" ]; then
    # shellcheck disable=SC2046
    "$BIN/terrain-gen" $(kind_flags "$kind") --levels "$EXTENDED" --first-level 11 --rows 10 \
      --cols 4 --seed $((SEED + 200 + k)) -o "$OUT/train-$kind-past.mp"
    terrains+=(-t "$OUT/train-$kind-past.mp")
  fi
  k=$((k + 1))
done

cmd=("$BIN/ppo-train" --config "$CONFIG" "${terrains[@]}" -o "$OUT/expert.policy"
     -l "$OUT/train.trainlog" -n "$ITERS" --seed "$SEED" --threads 0 --checkpoint "$OUT/train.ckpt")
# The robot file as a relative path too: the policy records its text, the log its name as typed.
[ -n "${ROBOT:-}" ] && cmd+=(--robot "$(realpath -m --relative-to=. "$ROBOT")")
if [ -n "${INIT_POLICY:-}" ]; then
  cmd+=(--init-policy "$INIT_POLICY" --critic-warmup "${CRITIC_WARMUP:-10}")
fi
# shellcheck disable=SC2206
[ -n "${EXTRA:-}" ] && cmd+=($EXTRA)
[ -f "$OUT/train.ckpt" ] && cmd+=(--resume "$OUT/train.ckpt")
printf '%q ' "${cmd[@]}" | sed "s|$ROOT/||g; s|$BUILD/bin/||g" >> "$OUT/command.txt"
echo "  # $(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown), $(date -u +%FT%TZ)" >> "$OUT/command.txt"
start=$(date +%s)
status=0
"${cmd[@]}" 2>> "$OUT/train.log" || status=$?
echo "wall_s=$(($(date +%s) - start)) exit=$status" >> "$OUT/command.txt"
[ "$status" -eq 0 ] || exit "$status"

# EVAL_EPISODES on each of the 20 evaluation tiles of every kind, spawn points drawn with seed 7.
rollouts=()
for kind in "${kinds[@]}"; do
  "$BIN/rollout" --policy "$OUT/expert.policy" --terrain "$OUT/eval-$kind.mp" --episodes-per-tile "${EVAL_EPISODES:-10}" \
    --seed 7 --summary-only -o "$OUT/eval-$kind.rollout"
  rollouts+=("$OUT/eval-$kind.rollout")
done
"$BIN/metrics" success "${rollouts[@]}" --format md --by controller,terrain,direction > "$OUT/success.md"
"$BIN/metrics" success "${rollouts[@]}" --by terrain,direction,level --format md > "$OUT/success_by_level.md"
cat "$OUT/success.md"
