#!/usr/bin/env bash
# Data-parallel ppo-train on one machine: 1 process x T threads against N processes x 1 thread (mpirun,
# --oversubscribe when N exceeds the cores), the same robots in all, alternating A B A B; then, on paper, the
# bytes each process gathers per iteration for the shipped network and for legged_gym's 512-256-128, and what
# they would cost on a 10 Gb/s link. The figures behind docs/BENCHMARKS.md "Data-parallel training".
# Usage: bench/train/mpi_scaling.sh BUILD_DIR [ITERATIONS] [ROUNDS] [PROCESSES]   (defaults 8, 2, 2)
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BIN="$(cd "${1:?build dir}" && pwd)/bin"; ITERS="${2:-8}"; ROUNDS="${3:-2}"; NP="${4:-2}"
T="$(mktemp -d)"; trap 'rm -rf "$T"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores"
"$BIN/terrain-gen" --type stairs --direction up --rows 10 --cols 4 -o "$T/train.mp"
args=(--config "$ROOT/share/configs/expert.toml" -t "$T/train.mp" -n "$ITERS" --seed 1 --json)
# Mean over the iterations after the first (start-up) of samples/s and of seconds in collectives.
summary() {
  tail -n +3 "$1" | grep -v '"end_of_stream"' | jq -s '{samples_per_second: ([.[].samples_per_second] | add / length),
    time_total: ([.[].time_total] | add / length), time_communication: ([.[].time_communication // 0] | add / length)}' -c
}
for r in $(seq "$ROUNDS"); do
  "$BIN/ppo-train" "${args[@]}" --threads "$(nproc)" -o "$T/a.policy" -l "$T/a.jsonl" 2> /dev/null
  echo "round $r, 1 process x $(nproc) threads: $(summary "$T/a.jsonl")"
  mpirun -np "$NP" "$BIN/ppo-train" "${args[@]}" --threads 1 -o "$T/b.policy" -l "$T/b.jsonl" 2> /dev/null
  echo "round $r, $NP processes x 1 thread:  $(summary "$T/b.jsonl")"
done
# On paper: every minibatch each process receives the other processes' gradients (N - 1) x P x 4 bytes
# (gathered, then summed in process order, so that every process holds the same bits; a ring all-reduce would
# move about 2 P x 4 bytes whatever N, but in an order that can differ between processes).
python3 - <<'PY'
def params(obs, hidden, out):
    sizes = [obs] + hidden + [out]
    return sum(a * b + b for a, b in zip(sizes, sizes[1:]))
updates = 5 * 4  # epochs x minibatches
for name, hidden in (("shipped 128-64-32", [128, 64, 32]), ("legged_gym 512-256-128", [512, 256, 128])):
    p = params(52, hidden, 16) + params(52, hidden, 1) + 16
    per_rank = lambda n: updates * (n - 1) * p * 4
    t = lambda n: per_rank(n) * 8 / 10e9
    # Weak scaling: 512 robots a process, about 1.5 s an iteration on today's 2 cores.
    limit = next(n for n in range(2, 100000) if t(n) > 0.1 * 1.5)
    print(f"{name}: {p} parameters; per process and iteration {per_rank(2)/1e6:.2f} MB at 2 processes, "
          f"{per_rank(16)/1e6:.1f} MB at 16; on 10 Gb/s {t(2)*1e3:.1f} ms at 2, {t(16)*1e3:.0f} ms at 16; "
          f"over 10 % of a 1.5 s iteration from {limit} processes")
PY
