#!/usr/bin/env bash
# Training-loop throughput on this machine, with its split (physics, inference, learning), and in the same run
# the update of the same networks on the same batch by our code and by PyTorch (bench/nn).
# Usage: [ROUNDS=1] [BASELINE=other/ppo-train] bench/train/throughput.sh BUILD_DIR [ITERATIONS=12] [HIDDEN=128,64,32] [ENVS=512]
# BASELINE: another build's ppo-train (an earlier commit), run in each round too, for a ratio on this machine.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; ITERS="${2:-12}"; HIDDEN="${3:-128,64,32}"; ENVS="${4:-512}"
OUT="$BUILD/bench-train"; mkdir -p "$OUT"
(cd "$ROOT" && BUILD="$BUILD" BUILD_ONLY=1 bash bench/nn/run.sh)
echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(sed -n "s/^model name[[:space:]]*: //p" /proc/cpuinfo | head -1), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$BUILD/bin/terrain-gen" --type flat --rows 10 --cols 4 -o "$OUT/flat.mp"
# The loop with our physics (the defaults: our LCP driver and wheel-on-face contacts) and with libode's Dantzig
# driver and ODE's cylinder-box collider, alternated ROUNDS times (this machine is shared: compare within a round).
loop() {  # label, ppo-train binary, extra ppo-train flags...
  local label="$1" bin="$2"; shift 2
  "$bin" --config "$ROOT/share/configs/expert.toml" -t "$OUT/flat.mp" -o "$OUT/p.policy" \
    -l "$OUT/log.jsonl" --json -n "$ITERS" --num-envs "$ENVS" --hidden "$HIDDEN" --threads 0 --seed 1 "$@" 2>/dev/null
  # Iterations 3.. (the first ones pay for the robots' landing and the allocator warming up).
  tail -n +4 "$OUT/log.jsonl" | grep -v '"end_of_stream"' | jq -rs --arg h "$HIDDEN" --arg n "$ENVS" --arg l "$label" '
    (map(.time_total) | add) as $t
    | "loop (\($l)): hidden \($h), \($n) robots x 24 steps: \((map(.samples_per_second) | add / length) | floor) samples/s; "
    + "physics \((map(.time_physics) | add) / $t * 1000 | floor / 10) %, "
    + "inference \((map(.time_inference) | add) / $t * 1000 | floor / 10) %, "
    + "learning \((map(.time_learning) | add) / $t * 1000 | floor / 10) %, "
    + "\(($t / length) * 1000 | floor) ms per iteration"'
}
for round in $(seq "${ROUNDS:-1}"); do
  loop "ours" "$BUILD/bin/ppo-train"
  [ -n "${BASELINE:-}" ] && loop "baseline $BASELINE" "$BASELINE"
  loop "libode LCP and collider" "$BUILD/bin/ppo-train" --sparse-lcp false --wheel-face-contacts false
done
# The update of this run (minibatch = robots x 24 / 4, 4 minibatches, 5 epochs, 52 observations, 16 actions),
# ours and PyTorch's, on every core.
mb=$(( ENVS * 24 / 4 ))
OMP_NUM_THREADS=$(nproc) "$BUILD/bench/update_bench" "$HIDDEN" "$mb" 4 5 52 16
if /usr/bin/python3 -c "import torch" 2>/dev/null; then
  /usr/bin/python3 "$ROOT/bench/nn/torch_update.py" "$HIDDEN" "$mb" 4 5 52 16 "$(nproc)"
else
  echo "PyTorch (Debian python3-torch) not installed: no comparison"
fi
