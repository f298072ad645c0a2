#!/usr/bin/env bats
# terrain-gen end to end: conventions (help, version, exit codes, atomic output, pipes) and stream content.

load test_helper

setup() {
  # Each test runs in an empty directory of its own; inputs it makes live one level up.
  enter_run_dir
}

# Run terrain-gen with the given arguments twice (to a file and to stdout): each must exit 2 with exactly one
# line on stderr and leave no output behind.
expect_usage_error() {
  run --separate-stderr terrain-gen "$@" -o out.mp
  [ "$status" -eq 2 ] || fail "terrain-gen $*: exit $status, expected 2 (stderr: $stderr)"
  [ -n "$stderr" ] || fail "terrain-gen $*: nothing on stderr"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "terrain-gen $*: expected one line on stderr, got: $stderr"
  [[ "$stderr" == terrain-gen:* ]] || fail "terrain-gen $*: message does not name the program: $stderr"
  [ -z "$(ls -A)" ] || fail "terrain-gen $*: left files behind: $(ls -A)"
  run --separate-stderr terrain-gen "$@" --json
  [ "$status" -eq 2 ] || fail "terrain-gen $* (stdout): exit $status"
  [ -z "$output" ] || fail "terrain-gen $* (stdout): wrote to stdout: $output"
}

@test "terrain-gen --help and --version exit 0" {
  run terrain-gen --help
  assert_success
  assert_output --partial "--type"
  assert_output --partial "--course"
  run terrain-gen --version
  assert_success
  assert_line --index 0 --regexp '^terrain-gen [0-9]+\.[0-9]+\.[0-9]+$'
}

@test "terrain-gen: the same seed gives identical bytes, another seed other bytes" {
  terrain-gen --type rough --direction up --rows 2 --cols 3 --seed 5 > a.mp
  terrain-gen --type rough --direction up --rows 2 --cols 3 --seed 5 > b.mp
  terrain-gen --type rough --direction up --rows 2 --cols 3 --seed 6 > c.mp
  [ -s a.mp ]
  cmp a.mp b.mp
  run cmp -s a.mp c.mp
  assert_failure
  # Courses with rough segments are seeded the same way.
  terrain-gen --course 'flat@2,rough-down:4@3' --seed 9 > d.mp
  terrain-gen --course 'flat@2,rough-down:4@3' --seed 9 > e.mp
  cmp d.mp e.mp
}

@test "terrain-gen --json: one JSON object per line, header first" {
  terrain-gen --type stairs --direction down --rows 2 --cols 3 --json > t.jsonl
  python3 -c 'import json,sys; [json.loads(l) for l in sys.stdin]' < t.jsonl
  run python3 - t.jsonl <<'EOF'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
h = lines[0]
assert h["format"] == "wheely.terrain" and h["version"] == "1.2", h
assert h["mode"] == "grid" and h["rows"] == 2 and h["cols"] == 3 and h["tile_size"] == 10, h
assert h["producer"].startswith("terrain-gen "), h
assert h["args"]["type"] == "stairs", h["args"]
assert len(h["levels"]) == 10 and h["levels"][9]["stair_step_height_m"] == 0.1
recs = lines[1:-1]
assert len(recs) == 6 and lines[-1] == {"end_of_stream": True, "records": 6}, lines[-1]
for i, r in enumerate(recs):
    assert r["kind"] == "tile" and r["index"] == i and r["row"] == i // 3 and r["col"] == i % 3, r
    assert r["type"] == "stairs" and r["direction"] == "down"
    assert abs(r["step_height"] - 0.01 * (r["row"] + 1)) < 1e-12
    assert len(r["geometry"]["boxes"]) == 10 and "heightfield" not in r["geometry"]
    assert abs(r["goal"]["center"][2] + 8 * r["step_height"]) < 1e-9
print("ok")
EOF
  assert_success
  assert_output "ok"
}

@test "terrain-gen: bad inputs exit 2 with one line and leave nothing behind" {
  expect_usage_error --type hill
  expect_usage_error --type stairs --direction up --rows 11
  expect_usage_error --type stairs --direction up --first-level 11 --rows 1
  expect_usage_error --type flat --rows 0
  expect_usage_error --type flat --cols -3
  expect_usage_error --type flat --tile-size -10
  expect_usage_error --type slope --direction up --resolution 0.3
  expect_usage_error --type rough --direction up --rough-cell 0.25
  expect_usage_error --type stairs
  expect_usage_error --type flat --direction up
  expect_usage_error --type slope --direction sideways
  expect_usage_error --course stairs-sideways:3
  expect_usage_error --course rough-up:11
  expect_usage_error --course slope-up:x
  expect_usage_error --course ''
  expect_usage_error --course 'flat,,flat'
  expect_usage_error --course flat --type flat
  expect_usage_error --type stairs --direction up --approach stairs-up
  expect_usage_error --type stairs --direction up --approach slope-sideways
  expect_usage_error --type slope --direction up --approach flat --approach-length 9
  expect_usage_error --type slope --direction up --approach stairs-down --approach-length 2.5
  expect_usage_error --course flat --approach stairs-up
  expect_usage_error --rows abc
  expect_usage_error --no-such-flag
  expect_usage_error
  printf 'level,stair_step_height_m,smooth_slope_deg,rough_slope_deg\n1,0.01,0,0\n2,0.02,1,1\n' > ../small.csv
  expect_usage_error --type flat --levels ../small.csv
}

@test "terrain-gen: a malformed levels table is a runtime error naming the line" {
  printf 'level,stair_step_height_m,smooth_slope_deg,rough_slope_deg\n1,0.01,zero,0\n' > ../bad.csv
  run --separate-stderr terrain-gen --type flat --levels ../bad.csv -o out.mp
  assert_equal "$status" 1
  assert_equal "$stderr" "terrain-gen: ../bad.csv: line 2: expected a number in column 3, found 'zero'"
  [ ! -e out.mp ]
}

@test "terrain-gen --type flat -o out.mp makes out.mp" {
  run --separate-stderr terrain-gen --type flat -o out.mp
  assert_success
  [ -z "$stderr" ]
  [ -s out.mp ]
  assert_equal "$(ls -A)" "out.mp"
  # msgpack: the header is a map (0x8X or 0xde) whose first key is "format".
  head -c 16 out.mp | od -An -c | grep -q 'f   o   r   m   a   t'
}

@test "terrain-gen | head -c 10 is quiet on stderr" {
  run --separate-stderr bash -c 'terrain-gen --type rough --direction up | head -c 10 | wc -c'
  [ -z "$stderr" ] || fail "stderr: $stderr"
  assert_output "10"
}

@test "terrain-gen --preview writes a PNG" {
  terrain-gen --type stairs --direction up --rows 2 --cols 3 --preview p.png -o t.mp
  [ -s t.mp ]
  assert_equal "$(head -c 8 p.png | od -An -tx1 | tr -d ' \n')" "89504e470d0a1a0a"
  # IHDR: 30 m x 20 m at 0.1 m per pixel.
  assert_equal "$(head -c 24 p.png | tail -c 8 | od -An -tx1 | tr -d ' \n')" "0000012c000000c8"
  terrain-gen --course 'flat@4,stairs-up:6,slope-down:8,rough-up:3' --preview c.png --preview-pixel 0.05 -o c.mp
  assert_equal "$(head -c 4 c.png | tail -c 3)" "PNG"
}

@test "terrain-gen --course: segments with roles, one goal at the far end" {
  terrain-gen --course 'flat@4,stairs-up:6,slope-down:8,rough-up:3' --course-width 4 --json > c.jsonl
  run python3 - c.jsonl <<'EOF'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
h, recs = lines[0], lines[1:-1]
assert h["mode"] == "course" and h["course"] == "flat@4,stairs-up:6,slope-down:8,rough-up:3" and h["course_width"] == 4
assert [r["role"] for r in recs] == ["spawn", "course", "course", "course", "course", "end"]
assert [r["type"] for r in recs] == ["flat", "flat", "stairs", "slope", "rough", "flat"]
assert [r["level"] for r in recs[1:5]] == [1, 6, 8, 3]
assert all(r["kind"] == "segment" for r in recs)
x = 0
for r in recs:
    assert abs(r["min"][0] - x) < 1e-9, r["min"]
    x = r["max"][0]
    assert r["goal"] == recs[0]["goal"] and r["spawn"] == recs[0]["spawn"]
assert abs(x - 30) < 1e-9
assert abs(recs[0]["goal"]["center"][0] - 29.5) < 1e-9 and recs[0]["goal"]["center"][1] == 2
assert recs[3]["geometry"]["heightfield"]["nx"] == 81 and recs[3]["geometry"]["heightfield"]["ny"] == 41
print("ok")
EOF
  assert_success
  assert_output "ok"
}

@test "terrain-gen --approach: junction tiles, each column's approach in its record" {
  terrain-gen --type stairs --direction down --rows 10 --cols 3 --approach slope-down,flat --json > j.jsonl
  run python3 - j.jsonl <<'EOF'
import json, math, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
h, recs = lines[0], lines[1:-1]
assert h["version"] == "1.2" and h["approaches"] == "slope-down,flat" and h["approach_length"] == 3, h
assert [r["approach"]["type"] + "-" + r["approach"]["direction"] for r in recs[:3]] == ["slope-down", "flat-none", "slope-down"]
r = recs[27]  # level 10, column 0: 3 m down at 14.5 degrees, then five 10 cm steps down
a = r["approach"]
assert a["level"] == 10 and abs(a["x0"] - 1) < 1e-9 and abs(a["x1"] - 4) < 1e-9 and a["slope_deg"] == 14.5, a
foot = -3 * math.tan(math.radians(14.5))
assert abs(r["goal"]["center"][2] - (foot - 0.5)) < 1e-5, r["goal"]
assert len(r["geometry"]["boxes"]) == 6 and r["geometry"]["heightfield"]["nx"] == 41
print("ok")
EOF
  assert_success
  assert_output "ok"
}

@test "terrain-gen --config reads settings from TOML; flags win" {
  printf 'type = "slope"\ndirection = "down"\nrows = 2\ncols = 2\n' > cfg.toml
  terrain-gen --config cfg.toml --cols 1 --json > t.jsonl
  run python3 -c 'import json,sys; ls=[json.loads(l) for l in sys.stdin]; h=ls[0]; print(h["type"], h["direction"], h["rows"], h["cols"], ls[-1]["records"])' < t.jsonl
  assert_output "slope down 2 1 2"
}
