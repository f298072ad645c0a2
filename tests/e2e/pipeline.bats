#!/usr/bin/env bats
# terrain-gen | rollout | metrics on a small stairs grid: the success table must match the episode records,
# with the counts, rates and 95 % Wilson intervals recomputed here from the records themselves; on a course, the
# failures table must place every failed episode where its final position lies against the course's segments.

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

@test "metrics failures: each failed episode on a course is placed by its end against the course's junctions" {
  spec="flat@2,stairs-up:8@2,slope-down:9@2,rough-up:10@2"
  terrain-gen --course "$spec" --seed 5 -o course.mp
  terrain-gen --course "$spec" --seed 5 --json -o course.jsonl
  rollout --policy "$ROOT/share/policies/flat.policy" --terrain course.mp --episodes-per-tile 12 --episode-length 12 \
    --summary-only --json | jq -c 'select(.kind == "episode")' > episodes.jsonl
  rollout --policy "$ROOT/share/policies/flat.policy" --terrain course.mp --episodes-per-tile 12 --episode-length 12 \
    --summary-only -o run.mp
  metrics failures -t course.mp -f json run.mp > places.jsonl
  # Every failed episode is counted once, at the place its final x gives against the course's segment records
  # (recomputed here: within 1.5 m of a segment's start after the first, the nearest such; else its kind or a strip).
  run python3 - course.jsonl episodes.jsonl places.jsonl <<'PY'
import collections, json, sys
records = [r for r in map(json.loads, open(sys.argv[1])) if "format" not in r and "end_of_stream" not in r]
segs = [(r["min"][0], r["max"][0], r["type"] if r["type"] == "flat" else r["type"] + "-" + r["direction"])
        for r in records if r["role"] == "course"]
def place(x):
    near = min(range(1, len(segs)), key=lambda i: abs(x - segs[i][0]))
    if abs(x - segs[near][0]) <= 1.5: return f"{segs[near - 1][2]}>{segs[near][2]}"
    if x < segs[0][0]: return "spawn"
    if x >= segs[-1][1]: return "end"
    return next(k for a, b, k in segs if a <= x < b)
eps = [json.loads(l) for l in open(sys.argv[2])]
want = collections.Counter(place(e["final_pos"][0]) for e in eps if not e["success"])
rows = [json.loads(l) for l in open(sys.argv[3])]
got = collections.Counter({r["place"]: r["failures"] for r in rows})
assert sum(want.values()) > 0, "no failures to place"
assert got == want, (got, want)
assert all(r["controller"] == "flat" and (r["where"] == "junction") == (">" in r["place"]) for r in rows), rows
assert abs(sum(r["share"] for r in rows) - 1) < 1e-9, rows
print("ok", dict(got))
PY
  assert_success
  assert_output --partial "ok"
  # A radius of 0 leaves no end at a junction; the count stays.
  run sh -c 'metrics failures -t course.mp --radius 0 -f csv run.mp | tail -n +2'
  assert_success
  refute_output --partial ",junction,"
  [ "$(echo "$output" | awk -F, '{ n += $4 } END { print n }')" -eq "$(jq -s 'map(select(.success | not)) | length' episodes.jsonl)" ]
}

@test "metrics failures: a grid without courses, another course, no terrain and a bad radius are refused" {
  terrain-gen --course "flat@2,stairs-up:3@2" -o course.mp
  terrain-gen --course "flat@2,stairs-up:3@3" -o other.mp
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o grid.mp
  rollout --controller bezier --terrain course.mp --episodes-per-tile 1 --episode-length 1 --summary-only -o run.mp
  run --separate-stderr metrics failures -t grid.mp run.mp
  [ "$status" -eq 1 ] && [ "${#stderr_lines[@]}" -eq 1 ] || fail "grid: $status: $stderr"
  assert_equal "$stderr" "metrics: grid.mp: a grid of tiles (mode 'grid') has no course segments: expected a course (terrain-gen --course) or a grid of courses (terrain-gen --random-courses)"
  run --separate-stderr metrics failures -t other.mp run.mp
  [ "$status" -eq 1 ] && [ "${#stderr_lines[@]}" -eq 1 ] || fail "other course: $status: $stderr"
  [[ "$stderr" == "metrics: run.mp: byte "*"field 'course': expected tile 0's course in other.mp, 'flat@2,stairs-up:3@3', got 'flat@2,stairs-up:3@2' (the episodes ran on another terrain)" ]] || fail "$stderr"
  run --separate-stderr metrics failures run.mp
  [ "$status" -eq 2 ] && [[ "$stderr" == *"--terrain is required"* ]] || fail "no terrain: $status: $stderr"
  run --separate-stderr metrics failures -t course.mp --radius -1 run.mp
  [ "$status" -eq 2 ] && [[ "$stderr" == *"--radius"*"expected 0 to 1000"* ]] || fail "radius: $status: $stderr"
}
