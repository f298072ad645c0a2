#!/usr/bin/env bash
# Fits the terrain selector on every expert acting on every terrain kind, and reports it on fresh terrain.
# Usage: scripts/fit-selector.sh OUT_DIR EXPERT.policy...   (each expert's kind is its file's name or its
# directory's: flat.policy, RUN_DIR/stairs-down/expert.policy)
# Histories: 5 s windows every 0.5 s on 20 m tiles (the flat expert crosses a 10 m tile in about 4 s, shorter
# than a window), levels 1-10 of all seven kinds; training on terrain seed 1 and spawn seed 1, the report on
# terrain seed 2 and spawn seed 2 (windows training never saw).
# FIT_SEED: selector-fit's --seed (default 1; the shipped file is seed 1's, picked by bench/selector/pick.sh);
# FIT_ARGS: more selector-fit flags.
# JUNCTIONS=1: training also reads windows from grids of junction tiles (terrain-gen --approach: 20 m tiles whose
# first 8 m are one of the six other kinds, one episode of 20 s a tile), labelled, like every window, by the kind
# under the robot at its newest step: the windows that straddle a change of kind, which single-kind tiles never
# give and courses are full of. The report stays on the plain seed-2 grids.
# PAST=1: training also reads windows from the ascending kinds' levels past Table II (share/terrains/extended.csv's
# levels 11-20, terrain seed 4, one episode of 20 s a tile), which docs/RESULTS.md's courses past the paper climb.
# Resumable: a history file that exists is kept (delete OUT_DIR to start over); the fit always runs.
set -euo pipefail
# shellcheck source=kinds.sh
. "$(dirname "$0")/kinds.sh"
out=$1
shift
mkdir -p "$out"
kinds=("${KINDS7[@]}")
episodes=${EPISODES:-3}
length=${EPISODE_LENGTH:-15}
for kind in "${kinds[@]}"; do
  type=${kind%-*}
  direction=${kind#*-}
  [ "$kind" = flat ] && direction=none
  for seed in 1 2; do
    args=(--type "$type" --rows 10 --cols 1 --tile-size 20 --seed "$seed")
    [ "$kind" != flat ] && args+=(--direction "$direction")
    terrain-gen "${args[@]}" -o "$out/terrain-$kind-$seed.mp"
  done
done
if [ -n "${JUNCTIONS:-}" ]; then
  for kind in "${kinds[@]}"; do
    type=${kind%-*}
    direction=${kind#*-}
    args=(--type "$type" --rows 10 --cols 6 --tile-size 20 --approach "$(other_kinds "$kind")" --approach-length 8 --seed 3)
    [ "$kind" != flat ] && args+=(--direction "$direction")
    terrain-gen "${args[@]}" -o "$out/terrain-$kind-junctions.mp"
  done
fi
if [ -n "${PAST:-}" ]; then
  extended="$(realpath -m --relative-to=. "$(dirname "$0")/../share/terrains/extended.csv")"
  for kind in "${ASCENDING[@]}"; do  # scripts/kinds.sh
    # shellcheck disable=SC2046
    terrain-gen $(kind_flags "$kind") --levels "$extended" --first-level 11 \
      --rows 10 --cols 2 --tile-size 20 --seed 4 -o "$out/terrain-$kind-past.mp"
  done
fi
# history_once FILE ROLLOUT-ARGS...: rollout's history records into FILE, unless FILE exists.
history_once() {
  local file=$1; shift
  [ -f "$file" ] || rollout "$@" --history 5 --history-every 0.5 --summary-only -o "$file"
}
for policy in "$@"; do
  name=$(basename "$policy" .policy)
  [ "$name" = expert ] && name=$(basename "$(dirname "$policy")")
  for kind in "${kinds[@]}"; do
    for seed in 1 2; do
      n=$episodes
      [ "$seed" = 2 ] && n=1
      history_once "$out/history-$seed-$name-on-$kind.mp" --policy "$policy" --terrain "$out/terrain-$kind-$seed.mp" \
        --episodes-per-tile "$n" --seed "$seed" --episode-length "$length" --threads 1
    done
    if [ -n "${JUNCTIONS:-}" ]; then
      history_once "$out/history-1-$name-on-$kind-junctions.mp" --policy "$policy" --terrain "$out/terrain-$kind-junctions.mp" \
        --episodes-per-tile 1 --seed 3 --episode-length 20 --threads 2
    fi
    if [ -n "${PAST:-}" ] && [[ " ${ASCENDING[*]} " == *" $kind "* ]]; then
      history_once "$out/history-1-$name-on-$kind-past.mp" --policy "$policy" --terrain "$out/terrain-$kind-past.mp" \
        --episodes-per-tile 1 --seed 4 --episode-length 20 --threads 2
    fi
  done
done
selector-fit "$out"/history-1-*.mp --test "$out"/history-2-*.mp --seed "${FIT_SEED:-1}" --threads 1 -o "$out/terrain.selector" \
  ${FIT_ARGS:-} > "$out/report.txt" 2> "$out/fit.log"
cat "$out/report.txt"
