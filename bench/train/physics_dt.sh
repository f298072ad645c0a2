#!/usr/bin/env bash
# The physics-step experiment: trains one kind at dt 0.01 with decimation 2 (control stays at 50 Hz) with the
# shipped settings, evaluates the policy at its own step and at dt 0.005 (rollout --physics-dt), and times the
# training loop at both steps, alternated in one run. The dt 0.005 policy to compare with is scripts/train-kinds.sh's run
# with the same kind, iterations, seed and EXTRA. Not a test: minutes to an hour.
# Usage: bench/train/physics_dt.sh BUILD_DIR KIND ITERATIONS OUT_DIR [SEED]
#   INIT_POLICY, CRITIC_WARMUP, EXTRA, EVAL_EPISODES: as scripts/train-kinds.sh; ROUNDS=N timing rounds (default 2, 0: none)
# Writes OUT_DIR/ (scripts/train-kinds.sh's files for the dt 0.01 run), OUT_DIR/eval-KIND-at-0.005.rollout, OUT_DIR/dt.md.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; KIND="${2:?kind}"; ITERS="${3:?iterations}"; OUT="${4:?output dir}"
SEED="${5:-1}"
BIN="$BUILD/bin"
mkdir -p "$OUT"
EXTRA="${EXTRA:-} --dt 0.01 --decimation 2" bash "$ROOT/scripts/train-kinds.sh" "$BUILD" "$KIND" "$ITERS" "$OUT" "$SEED"
"$BIN/rollout" --policy "$OUT/expert.policy" --terrain "$OUT/eval-$KIND.mp" --episodes-per-tile "${EVAL_EPISODES:-10}" \
  --seed 7 --summary-only --physics-dt 0.005 -o "$OUT/eval-$KIND-at-0.005.rollout"
{
  echo "## $KIND, $ITERS iterations, seed $SEED, trained at dt 0.01 x 2"
  echo
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores, $(date -u +%FT%TZ)"
  echo
  "$BIN/metrics" success "$OUT/eval-$KIND.rollout" "$OUT/eval-$KIND-at-0.005.rollout" \
    -l "evaluated at 0.01" -l "evaluated at 0.005" --by controller --format md
} > "$OUT/dt.md"
# The loop's throughput at both steps, alternated (the machine may be shared: compare within a round).
for round in $(seq "${ROUNDS:-2}"); do
  for step in "0.005 4" "0.01 2"; do
    read -r dt dec <<< "$step"
    "$BIN/ppo-train" --config "$ROOT/share/configs/expert.toml" -t "$OUT/train-$KIND.mp" -o "$OUT/timing.policy" \
      -l "$OUT/timing.jsonl" --json -n 12 --seed 1 --threads 0 --dt "$dt" --decimation "$dec" 2> /dev/null
    # Iterations 3.. (the first ones pay for the robots' landing and the allocator warming up).
    tail -n +4 "$OUT/timing.jsonl" | grep -v '"end_of_stream"' | jq -rs --arg s "$dt x $dec" --arg r "$round" \
      '"round \($r), dt \($s): \((map(.samples_per_second) | add / length) | floor) samples/s, physics \((map(.time_physics) | add) / (map(.time_total) | add) * 100 | floor) % of the loop"'
  done
done | tee -a "$OUT/dt.md"
rm -f "$OUT/timing.policy" "$OUT/timing.jsonl"
cat "$OUT/dt.md"
