#!/usr/bin/env bats
# wheely-sim end to end: conventions, the four modes, lockstep through a pipe, determinism, bad input.

load test_helper

setup() {
  enter_run_dir
}

# Field of the last record of a JSON Lines file (before its end record), by a Python expression on record r.
last() { python3 -c "import json,sys; r=[x for x in map(json.loads, open('$1')) if 'end_of_stream' not in x][-1]; print($2)"; }

# Exit status 2 or 1 with exactly one line on stderr and nothing on stdout.
expect_error() {
  local code="$1"
  shift
  run --separate-stderr "$@"
  [ "$status" -eq "$code" ] || fail "exit $status, expected $code: $stderr"
  [ -z "$output" ] || fail "wrote to stdout: $output"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "expected one line on stderr, got: $stderr"
  [[ "$stderr" == wheely-sim:* ]] || fail "message does not name the program: $stderr"
}

@test "--help and --version" {
  run --separate-stderr wheely-sim --help
  assert_success
  assert_output --partial "Usage"
  assert_output --partial "--mode"
  run wheely-sim --version
  assert_success
  assert_line --index 0 --regexp '^wheely-sim [0-9]+\.[0-9]+\.[0-9]+$'
}

@test "hold: the trajectory stream has its header and one record per control step" {
  run wheely-sim --duration 2 --json -o hold.json
  assert_success
  [ "$(wc -l < hold.json)" -eq 103 ]  # header, the initial state, 100 steps at 50 Hz, the end record
  run python3 -c "
import json
lines = [json.loads(l) for l in open('hold.json')]
h, recs = lines[0], lines[1:-1]
assert h['format'] == 'wheely.trajectory' and h['version'] == '1.1', h['format']
assert lines[-1] == {'end_of_stream': True, 'records': 101}, lines[-1]
assert h['joint_names'][:3] == ['FL_HU', 'FL_HL', 'FL_K'] and h['joint_names'][12:] == ['FL_W', 'FR_W', 'BL_W', 'BR_W']
for key in ['t', 'terrain', 'level', 'base_pos', 'base_quat', 'base_lin_vel', 'base_ang_vel', 'joint_pos', 'joint_vel', 'joint_torque', 'power']:
    assert key in recs[-1], key
assert 'action' not in recs[0] and len(recs[-1]['action']) == 16
assert len(recs[-1]['base_quat']) == 4 and len(recs[-1]['joint_torque']) == 16
assert abs(recs[-1]['t'] - 2.0) < 1e-12
assert 0.12 < recs[-1]['base_pos'][2] < 0.15, recs[-1]['base_pos']
print('ok')
"
  assert_success
  assert_output "ok"
}

@test "drive: rolls forward at wheel speed x radius" {
  run wheely-sim --mode drive --wheel-speed 10 --duration 4 --json -o drive.json
  assert_success
  # From 2 s to 4 s the robot covers 0.5 m/s x 2 s = 1.0 m, within 5 %.
  run python3 -c "
import json
r = [json.loads(l) for l in open('drive.json')][1:]
a, b = r[100], r[200]
v = (b['base_pos'][0] - a['base_pos'][0]) / (b['t'] - a['t'])
assert abs(v - 0.5) < 0.025, v
print('ok')
"
  assert_output "ok"
}

@test "the same settings give the same bytes; replaying a run's actions reproduces it" {
  wheely-sim --mode drive --duration 1 > a.mp
  wheely-sim --mode drive --duration 1 > b.mp
  cmp a.mp b.mp
  wheely-sim --mode drive --duration 1 --json -o a.json
  run wheely-sim --mode replay --actions a.mp --json -o replay.json
  assert_success
  [ "$(last a.json "r['base_pos']")" = "$(last replay.json "r['base_pos']")" ]
  [ "$(wc -l < a.json)" -eq "$(wc -l < replay.json)" ]
}

@test "pipe: a small script drives the robot in lockstep" {
  cat > driver.py <<'EOF'
import json, subprocess, sys
p = subprocess.Popen(["wheely-sim", "--mode", "pipe", "--json"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
p.stdin.write('{"format": "wheely.actions", "version": "1.0"}\n'); p.stdin.flush()
header = json.loads(p.stdout.readline())
state = json.loads(p.stdout.readline())
assert state["step"] == 0
for i in range(50):
    # A controller that reads each state before it answers: bend the front hips while rolling.
    a = [0.0] * len(header["joint_names"])
    a[1] = 1.0 if state["t"] > 0.5 else 0.0
    for k in range(12, 16): a[k] = 20.0
    p.stdin.write(json.dumps({"action": a}) + "\n"); p.stdin.flush()
    state = json.loads(p.stdout.readline())
    assert state["step"] == i + 1 and state["action"] == a
p.stdin.write('{"reset": true}\n'); p.stdin.flush()
state = json.loads(p.stdout.readline())
assert state["step"] == 0 and state["episode"] == 1
p.stdin.close()
assert json.loads(p.stdout.read()) == {"end_of_stream": True, "records": 52}  # then the stream ends
assert p.wait() == 0
print("ok", len(header["joint_names"]))
EOF
  run timeout 60 python3 driver.py
  assert_success
  assert_output "ok 16"
}

@test "pipe: msgpack actions work too" {
  # Header and one action, packed by hand: {"format":"wheely.actions","version":"1.0"} {"action":[0.0 x16]}
  python3 -c "
import struct, sys
def s(x): b = x.encode(); return bytes([0xa0 | len(b)]) + b
out = bytes([0x82]) + s('format') + s('wheely.actions') + s('version') + s('1.0')
out += bytes([0x81]) + s('action') + bytes([0xdc]) + struct.pack('>H', 16) + b''.join(b'\xcb' + struct.pack('>d', 0.0) for _ in range(16))
sys.stdout.buffer.write(out)" > actions.mp
  run bash -c "wheely-sim --mode pipe --json < actions.mp | wc -l"
  assert_success
  assert_output "4"
}

@test "a terrain tile from terrain-gen: stairs, with the tile's type and level in every record" {
  terrain-gen --type stairs --direction up --rows 2 --cols 1 --first-level 4 -o stairs.mp
  run wheely-sim --terrain stairs.mp --tile 1 --spawn random --seed 3 --duration 1 --json -o t.json
  assert_success
  [ "$(last t.json "r['terrain'], r['level']")" = "stairs 5" ]
  [ "$(head -1 t.json | python3 -c "import json,sys; print(json.load(sys.stdin)['terrain_type'])")" = "stairs" ]
}

@test "usage errors: exit 2, one line" {
  expect_error 2 wheely-sim --mode fly
  expect_error 2 wheely-sim --mode replay
  expect_error 2 wheely-sim --actions x.mp
  expect_error 2 wheely-sim --spawn 1,2,3
  expect_error 2 wheely-sim --dt -1
  expect_error 2 wheely-sim --solver magic
  expect_error 2 wheely-sim --duration 1 --mode pipe -o out.mp
  terrain-gen --type flat --rows 1 --cols 1 -o flat.mp
  expect_error 2 wheely-sim --terrain flat.mp --tile 3
  expect_error 2 wheely-sim --terrain flat.mp --spawn 50,50
  [ ! -e out.mp ]
}

@test "a value the library refuses is named by this program's flag" {
  expect_error 2 wheely-sim --spawn x
  [ "$stderr" = "wheely-sim: --spawn 'x': expected centre, random, or X,Y in metres" ]
  expect_error 2 wheely-sim --mode replay
  [ "$stderr" = "wheely-sim: --mode 'replay': needs --actions FILE" ]
  expect_error 2 wheely-sim --duration 1 --mode pipe -o out.mp
  [[ "$stderr" == *"drop --output"* ]]
}

@test "--quickstep-iterations: the simulation table's name, as in ppo-train (--iterations is gone)" {
  run wheely-sim --solver quickstep --quickstep-iterations 30 --duration 0.1 --json -o q.json
  assert_success
  [ "$(head -1 q.json | jq -r '.args["quickstep-iterations"]')" = "30" ]
  expect_error 2 wheely-sim --quickstep-iterations 0
  expect_error 2 wheely-sim --iterations 30
}

@test "runtime errors: exit 1, one line, no partial output" {
  expect_error 1 wheely-sim --robot nowhere.urdf -o out.mp
  expect_error 1 wheely-sim --terrain nowhere.mp -o out.mp
  expect_error 1 wheely-sim --mode replay --actions nowhere.mp -o out.mp
  printf 'not a robot' > bad.urdf
  expect_error 1 wheely-sim --robot bad.urdf -o out.mp
  [ ! -e out.mp ]
}

@test "bad actions on stdin: exit 1 with one line naming the line or field" {
  run --separate-stderr bash -c "printf '{\"format\":\"wheely.actions\",\"version\":\"1.0\"}\n{\"action\":[1,2]}\n' | wheely-sim --mode pipe --json"
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"line 2"*"action"* ]] || fail "$stderr"
  run --separate-stderr bash -c "printf '{\"format\":\"wheely.actions\",\"version\":\"1.0\"}\n{\"action\": [1,\n' | wheely-sim --mode pipe --json"
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"line 2: not valid JSON"* ]] || fail "$stderr"
  run --separate-stderr bash -c "printf '{\"format\":\"wheely.terrain\",\"version\":\"1.0\"}\n' | wheely-sim --mode pipe --json"
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"expected 'wheely.actions'"* ]] || fail "$stderr"
  run --separate-stderr bash -c "printf '' | wheely-sim --mode pipe --json"
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"empty input"* ]] || fail "$stderr"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]
}

@test "no NaN or infinity ever reaches the stream, even under saturating random actions" {
  python3 -c "
import json, random
random.seed(5)
print(json.dumps({'format': 'wheely.actions', 'version': '1.0'}))
for i in range(150):
    print(json.dumps({'action': [random.uniform(-100, 100) for _ in range(16)]}))" > random.json
  run wheely-sim --mode replay --actions random.json --json -o r.json
  assert_success
  run grep -c -E 'null|nan|inf' r.json
  assert_output "0"
}

@test "the man page is lint-clean" {
  run groff -man -ww -z "$BATS_TEST_DIRNAME/../../man/man1/wheely-sim.1"
  assert_success
  assert_output ""
}

@test "a ROS robot description: package:// meshes through --package-path or ROS_PACKAGE_PATH, stands on its wheels" {
  ros="$BATS_TEST_DIRNAME/../data/ros"
  urdf="$ros/quadwheel_description/urdf/quadwheel.urdf"
  expect_error 1 env -u ROS_PACKAGE_PATH wheely-sim --robot "$urdf" --duration 0.1 -o t.mp
  [[ "$stderr" == *"quadwheel.urdf: link 'base_link': collision mesh 'package://quadwheel_description/meshes/collision/base_collision.stl': package 'quadwheel_description' not found"* ]] ||
    fail "$stderr"
  wheely-sim --robot "$urdf" --package-path "$ros" --spawn-height 0.02 --duration 2 --json -o a.json
  ROS_PACKAGE_PATH="/nonexistent:$ros" wheely-sim --robot "$urdf" --spawn-height 0.02 --duration 2 --json -o b.json
  cmp <(tail -n +2 a.json) <(tail -n +2 b.json)
  # 13.3 kg in 17 bodies (the base with its sensors merged), 16 moving joints in the file's order.
  [ "$(head -n 1 a.json | jq '.robot_mass * 1000 | round')" -eq 13300 ]
  [ "$(head -n 1 a.json | jq '.body_names | length')" -eq 17 ]
  [ "$(head -n 1 a.json | jq -c '.joint_names[0:4]')" = '["FL_hip_joint","FL_thigh_joint","FL_calf_joint","FL_wheel_joint"]' ]
  # Dropped 2 cm, it stands on its four wheels (bodies 4, 8, 12, 16) with the footprint at the ground.
  [ "$(records a.json | tail -n 1 | jq -c '[.body_contact | to_entries[] | select(.value) | .key]')" = "[4,8,12,16]" ]
  [ "$(records a.json | tail -n 1 | jq '.base_pos[2] | fabs < 0.005')" = true ]
  [ "$(records a.json | tail -n 1 | jq .blown_up)" = false ]
}
