#!/bin/bash
# The time of one control step of the shipped controllers, their networks only (no physics): an expert, the
# student (one network with its history) and the gate (its network and the seven experts), one thread.
# Usage: bench/nn/controllers.sh [STEPS]   (default 20000; BUILD=build selects the CMake build)
set -euo pipefail
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
[ -f "$BUILD/CMakeCache.txt" ] || { echo "bench/nn: $BUILD is not a CMake build: run 'make build' first" >&2; exit 1; }
cmake --build "$BUILD" --target controller_bench -j"$(nproc)" > /dev/null
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2
OMP_NUM_THREADS=1 "$BUILD/bench/controller_bench" "${1:-20000}" share/policies/flat.policy \
  share/policies/student.policy share/policies/gate.gate
