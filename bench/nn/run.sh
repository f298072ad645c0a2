#!/bin/bash
# PPO update throughput, ours against PyTorch's on the CPU, for the network sizes issue 4 compares.
# Usage: bench/nn/run.sh [threads...]   (default: 1 and all cores). BUILD=build selects the CMake build to link;
# BUILD_ONLY=1 only builds $BUILD/bench/update_bench.
# Builds bench/nn/update_bench.cpp against $BUILD/libwheely.a with the flags that build used (so -march agrees).
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
[ -f "$BUILD/libwheely.a" ] || { echo "bench/nn: $BUILD/libwheely.a not found: run 'make build' first" >&2; exit 1; }
flags="$(bench/lib_flags.sh "$BUILD")"
bin="$BUILD/bench/update_bench"
mkdir -p "$BUILD/bench"
# shellcheck disable=SC2086
eval g++ $flags -fopenmp \
  bench/nn/update_bench.cpp "$BUILD/libwheely.a" -o "$bin"
[ "${BUILD_ONLY:-0}" = 1 ] && exit 0  # bench/train/throughput.sh only needs the binary
threads=("$@")
[ ${#threads[@]} -gt 0 ] || threads=(1 "$(nproc)")
have_torch=0
/usr/bin/python3 -c "import torch" 2>/dev/null && have_torch=1
[ $have_torch = 1 ] || echo "bench/nn: Debian's python3-torch is not installed; skipping the PyTorch comparison" >&2
for hidden in 512,256,128 256,128,64 128,64,32; do
  for t in "${threads[@]}"; do
    OMP_NUM_THREADS=$t "$bin" "$hidden" 4096 4 1
    [ $have_torch = 0 ] || /usr/bin/python3 bench/nn/torch_update.py "$hidden" 4096 4 1 48 16 "$t"
  done
done
