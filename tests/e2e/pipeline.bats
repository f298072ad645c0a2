#!/usr/bin/env bats
# terrain-gen | rollout | metrics on a small stairs grid: the success table must match the episode records,
# with the counts, rates and 95 % Wilson intervals recomputed here from the records themselves.

load test_helper

setup() {
  enter_run_dir
}

@test "terrain-gen | rollout | metrics: the success table is the episode records counted" {
  # Levels 3 and 4 (3 and 4 cm steps), 2 tiles each, on 3 m tiles: within 25 s the Bezier gait climbs the
  # one and mostly stalls on the other, so the table has successes and failures to count.
  terrain-gen --type stairs --direction up --rows 2 --cols 2 --first-level 3 --tile-size 3 -o stairs.mp
  terrain-gen --type stairs --direction up --rows 2 --cols 2 --first-level 3 --tile-size 3 |
    rollout --controller bezier --episodes-per-tile 2 --episode-length 25 --summary-only |
    metrics success -f json > table.jsonl
  # The same run's records as JSON (a rollout is deterministic: same seed and settings, same records).
  rollout --controller bezier --terrain stairs.mp --episodes-per-tile 2 --episode-length 25 --summary-only --json |
    jq -c 'select(.kind == "episode")' > episodes.jsonl
  [ "$(wc -l < episodes.jsonl)" -eq 8 ]
  # Counts per level by jq alone.
  run jq -s -c 'group_by(.level) | map({level: .[0].level, n: length, k: (map(select(.success)) | length)})' episodes.jsonl
  assert_success
  counts="$output"
  run jq -s -c 'map({level, n: .episodes, k: .successes})' table.jsonl
  assert_output "$counts"
  # Rates, falls and the Wilson intervals recomputed in full.
  run python3 - episodes.jsonl table.jsonl <<'PY'
import json, math, sys
eps = [json.loads(l) for l in open(sys.argv[1])]
groups = {}
for e in eps:
    g = groups.setdefault((e["controller"], e["terrain"], e["direction"], e["level"]), [0, 0, 0])
    g[0] += 1
    g[1] += 1 if e["success"] else 0
    g[2] += 1 if e["fell"] else 0
rows = [json.loads(l) for l in open(sys.argv[2])]
assert len(rows) == len(groups) == 2, (rows, groups)
z = 1.959963984540054
for r in rows:
    n, k, f = groups[(r["controller"], r["terrain"], r["direction"], r["level"])]
    assert r["episodes"] == n and r["successes"] == k and r["falls"] == f, (r, n, k, f)
    assert abs(r["success_rate"] - k / n) < 1e-9, r
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    assert abs(r["ci95_low"] - max(0.0, centre - half)) < 1e-6, r
    assert abs(r["ci95_high"] - min(1.0, centre + half)) < 1e-6, r
rates = {r["level"]: r["success_rate"] for r in rows}
assert sorted(rates) == [3, 4], rates
# The physics, not only the counting: 3 cm steps are within this gait's reach, 4 cm ones are harder.
assert rates[3] == 1.0 and rates[4] < 1.0, rates
for e in eps:
    assert e["success"] == (e["final_distance"] < 0.1), e
    assert e["success"] or e["duration"] == 25 or e["fell"], e
print("ok", rates)
PY
  assert_success
  assert_output --partial "ok"
}

@test "metrics --label names each input, over the controller its records carry" {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 |
    rollout --controller bezier --episodes-per-tile 1 --episode-length 1 --summary-only -o a.mp
  cp a.mp b.mp
  run metrics success -f csv --by controller -l before -l after a.mp b.mp
  assert_success
  assert_line --regexp '^before,1,'
  assert_line --regexp '^after,1,'
  run metrics success -f csv --by controller a.mp b.mp
  assert_line --index 1 --regexp '^bezier,2,'
}

@test "metrics -f json escapes a label's tab and control characters: every line is JSON" {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 |
    rollout --controller bezier --episodes-per-tile 1 --episode-length 1 --summary-only -o a.mp
  metrics success -f json --by controller -l "$(printf 'tab\there\001')" a.mp > table.jsonl
  run jq -r '.controller' table.jsonl
  assert_success
  assert_output "$(printf 'tab\there\001')"
  run grep -c "$(printf '\t')" table.jsonl
  assert_output 0
}
