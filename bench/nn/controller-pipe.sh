#!/bin/bash
# The time of one control step over the pipe, for a controller run outside the simulator (rollout or moe-run
# --obs-in): a driver process (controller_pipe_bench, bench/nn/controller_pipe_bench.cpp) writes one state record
# into a FIFO and waits for the whole action record from another, for an expert, the selector's mixture of the
# seven experts, the gate and the student. The states are 40 s of wheely-sim on a flat tile, in the record shape of
# its pipe mode. Each controller is timed back to back and at the robot's 50 Hz.
# Usage: bench/nn/controller-pipe.sh [STEPS]   (default 2000 a run; BUILD=build selects the CMake build)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
[ -f "$BUILD/CMakeCache.txt" ] || { echo "bench/nn: $BUILD is not a CMake build: run 'make build' first" >&2; exit 1; }
cmake --build "$BUILD" --target controller_pipe_bench rollout moe-run wheely-sim terrain-gen -j"$(nproc)" > /dev/null
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2
STEPS=${1:-2000}
P=share/policies
BIN=$BUILD/bin
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$BIN/terrain-gen" --type flat --rows 1 --cols 1 -o "$work/flat.mp"
"$BIN/wheely-sim" --mode drive --terrain "$work/flat.mp" --wheel-action-scale 5 --wheel-speed 4 --duration 40 \
  -o "$work/states.mp"
# shellcheck source=../../scripts/kinds.sh
. scripts/kinds.sh
EXPERTS=()
for k in "${KINDS7[@]}"; do EXPERTS+=(--expert "$k=$P/$k.policy"); done
echo "controller,steps,rate_hz,median_us,p90_us,p99_us,max_us"
for rate in 0 50; do
  run() { OMP_NUM_THREADS=1 "$BUILD/bench/controller_pipe_bench" "$1" "$work/states.mp" "$STEPS" "$rate" "${@:2}"; }
  run expert "$BIN/rollout" --policy "$P/flat.policy"
  run mixture "$BIN/moe-run" --selector "$P/terrain.selector" "${EXPERTS[@]}"
  run gate "$BIN/moe-run" --gate "$P/gate.gate"
  run student "$BIN/rollout" --policy "$P/student.policy"
done
