#!/usr/bin/env bash
# Which hidden sizes train fastest to a given success: the flat expert's settings (share/configs/expert.toml)
# with each actor/critic size, the same seed, and the wall time and iterations to 90 % success (over the log's
# window of 200 episodes), then the mean policy's success from random spawn points.
# Usage: bench/train/hidden.sh BUILD_DIR ITERATIONS OUT_DIR SIZES...   e.g. ... build 150 runs/hidden 64,32 128,64,32
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BIN="$(cd "${1:?build dir}" && pwd)/bin"; ITERS="${2:?iterations}"; OUT="${3:?output dir}"; shift 3
mkdir -p "$OUT"
"$BIN/terrain-gen" --type flat --rows 10 --cols 4 -o "$OUT/train.mp"
"$BIN/terrain-gen" --type flat --rows 10 --cols 2 --seed 1001 -o "$OUT/eval.mp"
echo "| hidden | parameters (actor) | iterations to 90 % | samples | loop time to 90 %, s | samples/s | learning share | rollout success (200 episodes) |"
echo "|---|---|---|---|---|---|---|---|"
for h in "$@"; do
  tag="${h//,/-}"
  "$BIN/ppo-train" --config "$ROOT/share/configs/expert.toml" -t "$OUT/train.mp" -o "$OUT/$tag.policy" \
    -l "$OUT/$tag.jsonl" --json -n "$ITERS" --seed 1 --threads 0 --hidden "$h" 2> "$OUT/$tag.log"
  "$BIN/rollout" --policy "$OUT/$tag.policy" --terrain "$OUT/eval.mp" --episodes-per-tile 10 --seed 7 \
    --summary-only --json -o "$OUT/$tag.eval.jsonl"
  wins=$(grep -c '"success":true' "$OUT/$tag.eval.jsonl" || true)
  tail -n +2 "$OUT/$tag.jsonl" | grep -v '"end_of_stream"' | jq -rs --arg h "$h" --arg wins "$wins" '
    (map(select(.success_rate >= 0.9)) | first) as $hit
    | (if $hit then $hit.iteration else null end) as $it
    | (if $it then (.[:$it] | map(.time_total) | add) else null end) as $t
    | (map(.samples_per_second) | add / length) as $sps
    | ((map(.time_learning) | add) / (map(.time_total) | add)) as $learn
    | ($h | split(",") | map(tonumber)) as $sizes
    | ([52] + $sizes + [16]) as $l
    | ([range(0; $l | length - 1)] | map($l[.] * $l[. + 1] + $l[. + 1]) | add) as $params
    | "| \($h) | \($params) | \($it // "not reached") | \(if $it then $hit.samples else "-" end) | \(if $t then ($t | floor) else "-" end) | \($sps | floor) | \(($learn * 1000 | floor) / 10) % | \($wins) / 200 |"'
done
