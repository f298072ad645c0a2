#!/usr/bin/env bash
# Simulator benchmark: Wheely in ODE (lib/sim) and in MuJoCo 2.2.2 on the same URDF and terrain tiles (flat,
# stairs, rough slope), 1 and 2 threads, dt 0.005, every robot rolling forward at 10 rad/s.
# Usage: bench/sim/run.sh [BUILD_DIR] [SECONDS]   (a CMake build folder; default build)
# Needs libmujoco-dev (the MuJoCo engine, an optional part of the build): installed here with apt-get when missing
# and run as root.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
SECONDS_TIMED="${2:-4}"
OUT="$BUILD/bench-sim"
mkdir -p "$OUT"

if ! dpkg-query -W -f='${Status}' libmujoco-dev 2>/dev/null | grep -q "install ok installed"; then
  if [ "$(id -u)" = 0 ]; then apt-get install -y -q libmujoco-dev >/dev/null; else echo "bench/sim: needs libmujoco-dev"; exit 1; fi
fi
# The programs are CMake targets (WHEELY_BENCH), linked through the library's target: its flags, its dependencies.
# Configuring again finds a MuJoCo installed since the last configure.
cmake -S "$ROOT" -B "$BUILD" -DWHEELY_BENCH=ON > /dev/null
cmake --build "$BUILD" --target ode_bench mujoco_bench terrain-gen -j"$(nproc)"
BENCH="$BUILD/bench"

# One tile each: flat, stairs up at level 5 (5 cm steps), rough slope up at level 5.
"$BUILD/bin/terrain-gen" --type flat --rows 1 --cols 1 -o "$OUT/flat.mp"
"$BUILD/bin/terrain-gen" --type stairs --direction up --rows 1 --cols 1 --first-level 5 -o "$OUT/stairs.mp"
"$BUILD/bin/terrain-gen" --type rough --direction up --rows 1 --cols 1 --first-level 5 -o "$OUT/rough.mp"

echo "# $(date -u +%Y-%m-%dT%H:%M:%SZ) $(sed -n "s/^model name[[:space:]]*: //p" /proc/cpuinfo | head -1), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $SECONDS_TIMED s timed per run"
for terrain in plane flat stairs rough; do
  t="$OUT/$terrain.mp"; [ "$terrain" = plane ] && t=plane
  for threads in 1 2; do
    # libode as Debian builds it; with our LDLT kernels; and with our LCP driver and wheel-on-face contacts too.
    "$BENCH/ode_bench" --terrain "$t" --threads "$threads" --seconds "$SECONDS_TIMED" --profile --ode-kernels libode \
      --ode-lcp libode --general-collider
    "$BENCH/ode_bench" --terrain "$t" --threads "$threads" --seconds "$SECONDS_TIMED" --profile --ode-kernels ours \
      --ode-lcp libode --general-collider
    "$BENCH/ode_bench" --terrain "$t" --threads "$threads" --seconds "$SECONDS_TIMED" --profile
    "$BENCH/mujoco_bench" --terrain "$t" --threads "$threads" --seconds "$SECONDS_TIMED" --profile
  done
done
