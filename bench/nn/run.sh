#!/bin/bash
# PPO update throughput, ours against PyTorch's on the CPU, for three network sizes (512,256,128; 256,128,64; 128,64,32).
# Usage: bench/nn/run.sh [threads...]   (default: 1 and all cores). BUILD=build selects the CMake build to link;
# BUILD_ONLY=1 only builds $BUILD/bench/update_bench.
# update_bench is a CMake target (WHEELY_BENCH), linked through the library's target, so -march agrees.
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
[ -f "$BUILD/CMakeCache.txt" ] || { echo "bench/nn: $BUILD is not a CMake build: run 'make build' first" >&2; exit 1; }
cmake -S . -B "$BUILD" -DWHEELY_BENCH=ON > /dev/null
cmake --build "$BUILD" --target update_bench -j"$(nproc)"
bin="$BUILD/bench/update_bench"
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
