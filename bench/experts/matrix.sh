#!/usr/bin/env bash
# The cross matrix: every policy on every terrain kind, on evaluation grids whose seeds no shipped training run
# used, through rollout | metrics. Prints a Markdown table of success (%) with 95 % intervals, one row per policy,
# one column per kind, the best cell of each column in bold (and any whose interval holds that best figure).
# Not a test: minutes to an hour.
# Usage: bench/experts/matrix.sh BUILD_DIR OUT_DIR [POLICY...]
#   default policies: share/policies/*.policy (a policy linked under several names counted once)
#   EPISODES=N per tile (default 5: 10 levels x 2 tiles x 5 = 100 a cell); SEED (default 4242: grids seed
#   SEED + k, spawns seed SEED); KINDS (default the seven); LEVELS (terrain-gen --levels table); DR=1 adds
#   --domain-randomization with one stated randomisation for every policy, whatever it trained with: friction
#   DR_FRICTION (default 0.25,1.25) and added base mass DR_MASS kg (default 0,1.5), the shipped experts';
#   OWN=1 runs each policy only on the kind it is named after (all kinds for a policy named after none, e.g.
#   generalist).
# Writes OUT_DIR/POLICY.KIND.rollout, OUT_DIR/success.csv (one row per policy and kind) and OUT_DIR/matrix.md.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BIN="$(cd "${1:?build dir}" && pwd)/bin"; OUT="${2:?output dir}"; shift 2
given=("$@")
[ ${#given[@]} -gt 0 ] || given=("$ROOT"/share/policies/*.policy)
# A policy linked under several kinds' names (slope-up.policy -> stairs-up.policy) is evaluated once, under the
# name of the file it links to, with its other names noted in the table.
policies=(); declare -A aliases=()
for p in "${given[@]}"; do
  real="$(readlink -f "$p")"
  name="$(basename "$p" .policy)"; target="$(basename "$real" .policy)"
  if [ -z "${aliases[$real]+x}" ]; then policies+=("$real"); aliases[$real]=""; fi
  [ "$name" != "$target" ] && aliases[$real]="${aliases[$real]:+${aliases[$real]}, }$name"
done
EPISODES="${EPISODES:-5}"; SEED="${SEED:-4242}"
# shellcheck source=../../scripts/kinds.sh
. "$ROOT/scripts/kinds.sh"
KINDS="${KINDS:-$(all_kinds)}"
IFS=, read -r -a kinds <<< "$KINDS"
mkdir -p "$OUT"
echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), $(nproc) cores" >&2
levels=(); [ -n "${LEVELS:-}" ] && levels=(--levels "$LEVELS")
dr=(); [ "${DR:-0}" = 1 ] && dr=(--domain-randomization --friction-range "${DR_FRICTION:-0.25,1.25}"
                                 --added-mass-range "${DR_MASS:-0,1.5}")

k=0
for kind in "${kinds[@]}"; do
  flags=$(kind_flags "$kind") || exit 2
  # shellcheck disable=SC2086
  "$BIN/terrain-gen" $flags "${levels[@]}" --rows 10 --cols 2 --seed $((SEED + k)) -o "$OUT/eval-$kind.mp"
  k=$((k + 1))
done

echo "policy,kind,episodes,successes,success_rate,ci95_low,ci95_high,falls,mean_speed,aliases" > "$OUT/success.csv"
for policy in "${policies[@]}"; do
  name="$(basename "$policy" .policy)"
  names=" $name ${aliases[$policy]//,/ } "
  own=0
  for kind in "${kinds[@]}"; do [[ "$names" == *" $kind "* ]] && own=1; done
  for kind in "${kinds[@]}"; do
    [ "${OWN:-0}" = 1 ] && [ "$own" = 1 ] && [[ "$names" != *" $kind "* ]] && continue
    r="$OUT/$name.$kind.rollout"
    "$BIN/rollout" --policy "$policy" --terrain "$OUT/eval-$kind.mp" --episodes-per-tile "$EPISODES" --seed "$SEED" \
      --summary-only "${dr[@]}" -o "$r"
    row=$("$BIN/metrics" success "$r" --by controller -f csv | tail -n 1 | cut -d, -f2-)
    speed=$("$BIN/metrics" episodes "$r" --by controller -f csv | python3 -c '
import csv, sys
rows = list(csv.DictReader(sys.stdin))
print(rows[-1].get("mean_speed", "") if rows else "")')
    echo "$name,$kind,$row,$speed,\"${aliases[$policy]}\"" >> "$OUT/success.csv"
    echo "$name on $kind: $row" >&2
  done
done

python3 - "$OUT/success.csv" "$KINDS" > "$OUT/matrix.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
kinds = sys.argv[2].split(",")
policies = list(dict.fromkeys(r["policy"] for r in rows))
cell = {(r["policy"], r["kind"]): r for r in rows}
best = {k: max((float(cell[p, k]["success_rate"]) for p in policies if (p, k) in cell), default=0.0) for k in kinds}
print("| policy \\ terrain | " + " | ".join(kinds) + " |")
print("|---|" + "---|" * len(kinds))
for p in policies:
    out = []
    for k in kinds:
        r = cell.get((p, k))
        if r is None:
            out.append("")
            continue
        s, lo, hi = (100 * float(r[f]) for f in ("success_rate", "ci95_low", "ci95_high"))
        text = f"{s:.0f} ({lo:.0f}-{hi:.0f})"
        # Bold: the column's best, or tied with it within this cell's interval.
        out.append(f"**{text}**" if hi >= 100 * best[k] - 1e-9 else text)
    alias = next((r["aliases"] for r in rows if r["policy"] == p and r.get("aliases")), "")
    label = f"{p} (= {alias})" if alias else p
    print(f"| {label} | " + " | ".join(out) + " |")
n = {r["episodes"] for r in rows}
print(f"\nSuccess in % (95 % interval), {', '.join(sorted(n))} episodes a cell; bold: best in its column or tied with it.")
PY
cat "$OUT/matrix.md"
