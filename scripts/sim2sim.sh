#!/usr/bin/env bash
# Sim2sim: every shipped policy on its kind's Table II grid (docs/RESULTS.md's Fig. 6 grids: terrain seeds
# 6100 + k, 50 spawns a tile from seed 61) in ODE and in MuJoCo, the same episodes in both (one --shard of them),
# then one table of success with 95 % Wilson intervals (docs/sim2sim.md).
# Usage: scripts/sim2sim.sh [BUILD_DIR] [OUT_DIR]   (default build, out/sim2sim; finished files are reused)
# Environment: SHARD=I/N (default 0/10: 100 of each expert's 1000 episodes), WIDE_SHARD=I/N for the all-kind
#   policies on each of the seven grids (default 0/70: about 15 a grid), POLICIES="flat climber ..." (default all),
#   MUJOCO=KEY=VALUE,... (MuJoCo settings, rollout --mujoco; the output names carry TAG, default "mujoco"),
#   ENGINES="ode mujoco", THREADS (default 1), POLICY_DIR (where POLICY.policy is, default share/policies; e.g.
#   share/policies/robust, or share/policies/go2w with LEVELS=share/terrains/go2w-levels.csv: each policy drives the
#   robot it names), LEVELS (the grids' difficulty table, terrain-gen --levels; give it its own OUT_DIR).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:-$ROOT/build}" && pwd)"
OUT="${2:-$ROOT/out/sim2sim}"
SHARD="${SHARD:-0/10}"
WIDE_SHARD="${WIDE_SHARD:-0/70}"
THREADS="${THREADS:-1}"
POLICY_DIR="$(cd "${POLICY_DIR:-$ROOT/share/policies}" && pwd)"
ENGINES="${ENGINES:-ode mujoco}"
TAG="${TAG:-mujoco}"
# shellcheck source=scripts/kinds.sh
. "$ROOT/scripts/kinds.sh"
POLICIES="${POLICIES:-${KINDS7[*]} climber generalist student}"
export PATH="$BUILD/bin:$PATH"
mkdir -p "$OUT"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2

# The grids, exactly as scripts/results.sh makes them.
for i in "${!KINDS7[@]}"; do
  kind=${KINDS7[$i]}
  # shellcheck disable=SC2046
  [ -s "$OUT/grid-$kind.mp" ] || terrain-gen $(kind_flags "$kind") ${LEVELS:+--levels "$LEVELS"} --rows 10 --cols 2 \
    --seed $((6100 + i)) -o "$OUT/grid-$kind.mp"
done

# grids_of POLICY: the kinds it is evaluated on (an expert its own, the climber stairs-up, the rest all seven).
grids_of() {
  case "$1" in
    climber) echo stairs-up ;;
    generalist|student) echo "${KINDS7[@]}" ;;
    *) echo "$1" ;;
  esac
}

for policy in $POLICIES; do
  shard=$SHARD
  case "$policy" in generalist|student) shard=$WIDE_SHARD ;; esac
  for kind in $(grids_of "$policy"); do
    for engine in $ENGINES; do
      name=$engine
      flags=(--engine "$engine")
      if [ "$engine" = mujoco ]; then
        name=$TAG
        [ -n "${MUJOCO:-}" ] && flags+=(--mujoco "$MUJOCO")
      fi
      file="$OUT/$policy-$kind-$name.rollout"
      [ -s "$file" ] && continue
      echo "$(date -u +%H:%M:%S) $policy on $kind in $name" >&2
      rollout --policy "$POLICY_DIR/$policy.policy" --terrain "$OUT/grid-$kind.mp" --episodes-per-tile 50 \
        --seed 61 --summary-only --shard "$shard" --threads "$THREADS" "${flags[@]}" -o "$file.part"
      mv "$file.part" "$file"
    done
  done
done

"${PYTHON:-python3}" "$ROOT/scripts/sim2sim_table.py" "$OUT" $POLICIES
