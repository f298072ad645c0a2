#!/usr/bin/env bats
# Hostile inputs end in one line and exit 1, never a crash or a shorter run: streams cut at a record boundary,
# cut action streams, URDFs with a link cycle, bad XML, deep nesting, sizes past ODE's range or shapes without
# sizes, huge boxes within it, action records without an action, selector data that cannot be fitted, reports that
# cannot be written.

load test_helper

setup() {
  enter_run_dir
}

# Exit 1 with exactly one line on stderr, starting with "$1: " and containing $2.
expect_runtime_error() {
  local program=$1 what=$2
  shift 2
  run --separate-stderr timeout 60 "$program" "$@"
  [ "$status" -eq 1 ] || fail "$program $*: exit $status, expected 1 (stderr: $stderr)"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$program $*: expected one line, got: $stderr"
  [[ "$stderr" == "$program: "*"$what"* ]] || fail "$program $*: message lacks '$what': $stderr"
}

@test "wheely-sim replay: an action stream cut inside a record is an error at its byte" {
  wheely-sim --duration 0.2 -o traj.mp
  head -c 5000 traj.mp > cut.mp
  expect_runtime_error wheely-sim "cut.mp: byte " --mode replay --actions cut.mp -o out.mp
  [[ "$stderr" == *": truncated ("* ]] || fail "$stderr"
  [ ! -e out.mp ]
  # Pipe mode reads its actions through the same reader (tests/unit/sim/action_input_test.cpp cuts at every byte).
  run --separate-stderr bash -c "head -c 1360 traj.mp | wheely-sim --mode pipe > out.mp"
  [ "$status" -eq 1 ] && [[ "$stderr" == *"<stdin>: byte "* ]] || fail "pipe: exit $status: $stderr"
}

# The first KEEP records of a msgpack stream after its header, cut at a record boundary (no end record), to stdout.
first_records() {
  /usr/bin/python3 - "$@" <<'PY'
import msgpack, sys
data = open(sys.argv[1], "rb").read()
u = msgpack.Unpacker(raw=False, strict_map_key=False)
u.feed(data)
ends = []
for _ in u:
    ends.append(u.tell())
sys.stdout.buffer.write(data[:ends[int(sys.argv[2])]])
PY
}

@test "a stream cut at a record boundary is an error in every reader; a whole one reads, through a pipe too" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  rollout --controller bezier --terrain flat.mp --episodes-per-tile 2 --episode-length 1 --summary-only -o whole.mp
  first_records whole.mp 3 > cut.mp
  local said="the stream was cut: it ends after 3 records without its end record (every wheely.rollout 1.3 stream"
  expect_runtime_error metrics "cut.mp: byte $(stat -c %s cut.mp): $said" success cut.mp
  # A killed producer upstream leaves a shorter, valid stream in the pipe: no longer read as the whole.
  run --separate-stderr bash -c "head -c $(stat -c %s cut.mp) whole.mp | metrics success -"
  [ "$status" -eq 1 ] && [[ "$stderr" == "metrics: <stdin>: byte "*": $said"* ]] || fail "exit $status: $stderr"
  run --separate-stderr bash -c "terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 |
    rollout --controller bezier --episodes-per-tile 2 --episode-length 1 --summary-only | metrics success -"
  [ "$status" -eq 0 ] && [ "$output" = "$(metrics success whole.mp)" ] || fail "exit $status: $stderr"
  # The other readers: a rollout's histories (selector-fit), a terrain (rollout, moe-run, ppo-train), a trajectory
  # (wheely-sim replay), each refused the same way.
  rollout --controller bezier --terrain flat.mp --episode-length 2 --history 1 --history-every 0.5 --summary-only \
    -o windows.mp
  first_records windows.mp 2 > windows-cut.mp
  expect_runtime_error selector-fit "windows-cut.mp: byte " -o s.selector windows-cut.mp windows.mp
  [[ "$stderr" == *": the stream was cut: it ends after 2 records"* ]] || fail "$stderr"
  first_records flat.mp 1 > flat-cut.mp
  local terrain_said="flat-cut.mp: byte $(stat -c %s flat-cut.mp): the stream was cut: it ends after 1 records"
  expect_runtime_error rollout "$terrain_said" --controller bezier --terrain flat-cut.mp -o out.mp
  expect_runtime_error moe-run "$terrain_said" --expert flat="$ROOT/share/policies/flat.policy" --oracle \
    --terrain flat-cut.mp -o out.mp
  expect_runtime_error ppo-train "$terrain_said" -t flat-cut.mp -n 1 -o p.policy
  wheely-sim --duration 0.1 -o traj.mp
  first_records traj.mp 3 > traj-cut.mp
  expect_runtime_error wheely-sim "traj-cut.mp: byte $(stat -c %s traj-cut.mp): the stream was cut: it ends after 3" \
    --mode replay --actions traj-cut.mp -o out.mp
  [ ! -e out.mp ] && [ ! -e s.selector ] && [ ! -e p.policy ]
}

@test "streams of the versions before the end record read as before; a killed training run's log reads to its end" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  rollout --controller bezier --terrain flat.mp --episodes-per-tile 2 --episode-length 1 --summary-only -o whole.mp
  # The same records as version 1.2, which had no end record, read as the whole stream.
  first_records whole.mp 4 | python3 -c 'import sys; d = sys.stdin.buffer.read(); sys.stdout.buffer.write(d.replace(b"\xa7version\xa31.3", b"\xa7version\xa31.2", 1))' > old.mp
  cmp -s old.mp whole.mp && fail "not rewritten"
  [ "$(metrics success old.mp)" = "$(metrics success whole.mp)" ]
  first_records whole.mp 3 | python3 -c 'import sys; d = sys.stdin.buffer.read(); sys.stdout.buffer.write(d.replace(b"\xa7version\xa31.3", b"\xa7version\xa31.2", 1))' > old-short.mp
  run --separate-stderr metrics success old-short.mp
  [ "$status" -eq 0 ] && [ -z "$stderr" ] || fail "exit $status: $stderr"
  # Every training log shipped (version 1.0) reads.
  for log in "$ROOT"/share/policies/*.trainlog; do
    run --separate-stderr metrics curve -f csv "$log"
    [ "$status" -eq 0 ] && [ -z "$stderr" ] && [ "${#lines[@]}" -ge 2 ] || fail "$log: exit $status: $stderr"
  done
  # A log of this version without its end record, as a killed run leaves it: read whole, with a note.
  ppo-train -t flat.mp -n 3 --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 -o p.policy -l run.log 2> /dev/null
  first_records run.log 2 > killed.log
  run --separate-stderr metrics curve -f csv killed.log
  [ "$status" -eq 0 ] && [ "${#lines[@]}" -eq 3 ] || fail "exit $status: $output $stderr"
  [ "$stderr" = "metrics: killed.log: note: no end record after 2 records: its run was stopped before it finished, or is still going; read to its last whole record" ] || fail "$stderr"
}

@test "a URDF with a link cycle or a link with two parents is an error in every program, not a crash" {
  # A fixed joint from the front-left wheel back up to its own hip closes a cycle (the loader recursed without end).
  sed 's|</robot>|<joint name="loop" type="fixed"><parent link="FL_wheel"/><child link="FL_hip"/></joint></robot>|' \
    "$ROOT/robots/wheely.urdf" > cycle.urdf
  # One to the front-right hip gives that hip two parents (it was loaded twice).
  sed 's|</robot>|<joint name="loop" type="fixed"><parent link="FL_wheel"/><child link="FR_hip"/></joint></robot>|' \
    "$ROOT/robots/wheely.urdf" > twice.urdf
  expect_runtime_error wheely-sim "cycle.urdf: link 'FL_hip' has two parents (joints 'FL_HU' and 'loop')" \
    --robot cycle.urdf -o out.mp
  expect_runtime_error wheely-sim "twice.urdf: link 'FR_hip' has two parents (joints 'FR_HU' and 'loop')" \
    --robot twice.urdf -o out.mp
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o flat.mp
  expect_runtime_error rollout "has two parents" --controller bezier --robot cycle.urdf --terrain flat.mp -o out.mp
  expect_runtime_error ppo-train "has two parents" -r cycle.urdf -t flat.mp -o p.policy -n 1
  [ ! -e out.mp ] && [ ! -e p.policy ]
}

@test "malformed URDF XML names the line" {
  printf '<robot name="r">\n<link name="a">\n<inertial>\n</link>\n</robot>\n' > bad.urdf
  expect_runtime_error wheely-sim "bad.urdf: line 4, column" --robot bad.urdf
  sed 's|<mass value="[^"]*"|<mass value="heavy"|' "$ROOT/robots/wheely.urdf" > heavy.urdf
  expect_runtime_error wheely-sim "<mass value=\"heavy\">: 'heavy' is not a number" --robot heavy.urdf
}

@test "a URDF nested 10,000 deep is an error in every program that loads one, not a segmentation fault" {
  python3 -c '
import sys
n = 10000
sys.stdout.write("<robot name=\"deep\">\n" + "<a>" * n + "</a>" * n + "</robot>\n")' > deep.urdf
  local says="deep.urdf: line 2: elements nested more than 100 deep"
  expect_runtime_error wheely-sim "$says" --robot deep.urdf -o out.mp
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o flat.mp
  expect_runtime_error rollout "$says" --controller bezier --robot deep.urdf --terrain flat.mp -o out.mp
  expect_runtime_error ppo-train "$says" -r deep.urdf -t flat.mp -o p.policy -n 1
  wheely-sim --duration 0.04 -o traj.mp
  expect_runtime_error metrics "$says" replay traj.mp --robot deep.urdf -o page.html
  [ ! -e out.mp ] && [ ! -e p.policy ] && [ ! -e page.html ]
}

@test "URDF sizes, masses and origins past ODE's range are refused before ODE sees them" {
  # Each of these aborted inside ODE (exit 134) once the robot was stepped.
  local urdf="$ROOT/robots/wheely.urdf"
  sed '0,/<mass value="0.376"/s//<mass value="1e200"/' "$urdf" > mass.urdf
  sed '0,/<box size="0.13 0.035 0.03"/s//<box size="1e4 0.035 0.03"/' "$urdf" > box.urdf
  sed '0,/<cylinder radius="0.05" length="0.015"/s//<sphere radius="1e308"/' "$urdf" > sphere.urdf
  sed '0,/<origin xyz="0.125 0.075 0"/s//<origin xyz="1e308 0.075 0"/' "$urdf" > origin.urdf
  expect_runtime_error wheely-sim "mass.urdf: line 31: <mass value=\"1e200\">: '1e200' is beyond 10000 kg" \
    --robot mass.urdf --duration 1 -o out.mp
  expect_runtime_error wheely-sim "box.urdf: line 36: <box size=\"1e4 0.035 0.03\">: '1e4' is beyond 100 m" \
    --robot box.urdf --duration 1 -o out.mp
  expect_runtime_error wheely-sim "<sphere radius=\"1e308\">: '1e308' is beyond 100 m" --robot sphere.urdf -o out.mp
  expect_runtime_error wheely-sim "<origin xyz=\"1e308 0.075 0\">: '1e308' is beyond 100 m" --robot origin.urdf -o out.mp
  [ ! -e out.mp ]
}

@test "URDF boxes of 30 m on a leg are simulated by the sparse LCP driver, not an abort inside ODE" {
  # Hundreds of contact rows: the driver's calls on its sub-problem overflowed the step's arena (exit 134).
  sed '0,/<box size="0.13 0.035 0.03"/s//<box size="30 30 30"/;0,/<box size="0.14 0.02 0.03"/s//<box size="30 30 30"/' \
    "$ROOT/robots/wheely.urdf" > leg.urdf
  run --separate-stderr timeout 60 wheely-sim --robot leg.urdf --duration 0.2 --json -o out.jsonl
  [ "$status" -eq 0 ] && [ -z "$stderr" ] || fail "exit $status: $stderr"
  [ "$(jq -s '[.[] | select(has("step"))] | length' out.jsonl)" -ge 11 ] || fail "$(wc -l < out.jsonl) lines"
}

@test "URDF shapes without their size, geometry without a shape and collisions without geometry are refused" {
  local urdf="$ROOT/robots/wheely.urdf"
  sed '0,/<box size="0.13 0.035 0.03"\/>/s//<box\/>/' "$urdf" > box.urdf
  sed '0,/<cylinder radius="0.05" length="0.015"\/>/s//<cylinder length="0.015"\/>/' "$urdf" > cylinder.urdf
  sed '0,/<geometry><box size="0.13 0.035 0.03"\/><\/geometry>/s//<geometry\/>/' "$urdf" > empty.urdf
  expect_runtime_error wheely-sim "box.urdf: line 36: <box>: no 'size' attribute" --robot box.urdf -o out.mp
  expect_runtime_error wheely-sim "cylinder.urdf: line 58: <cylinder>: no 'radius' attribute" --robot cylinder.urdf -o out.mp
  expect_runtime_error wheely-sim "empty.urdf: line 36: <geometry>: no shape" --robot empty.urdf -o out.mp
  # A collision without a <geometry> loaded with exit 0, the link colliding with nothing.
  sed '0,/<geometry><box size="0.13 0.035 0.03"\/><\/geometry>/s///' "$urdf" > none.urdf
  expect_runtime_error wheely-sim "none.urdf: line 34: <collision>: no <geometry>" --robot none.urdf -o out.mp
}

@test "wheely-sim replay: an action record without an action is an error, as in pipe mode" {
  printf '{"format": "wheely.actions", "version": "1.0"}\n{"action": [%s]}\n{"actions": []}\n' \
    "0,0,0,0,0,0,0,0,0,0,0,0,0,0,0,0" > actions.jsonl
  expect_runtime_error wheely-sim "actions.jsonl: line 3: field 'action': expected to be present" \
    --mode replay --actions actions.jsonl -o out.mp
  [ ! -e out.mp ]
  run --separate-stderr wheely-sim --mode pipe < actions.jsonl
  [ "$status" -eq 1 ] && [[ "$stderr" == *"<stdin>: line 3: field 'action': expected to be present" ]] || fail "$stderr"
}

@test "selector-fit: a lost report, a training split of one kind, an empty test set and a control period no run gives fail with one line" {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 4 -o flat.mp
  terrain-gen --type stairs --direction up --rows 1 --cols 1 --tile-size 4 -o stairs.mp
  local h=(--controller bezier --episode-length 1.5 --history 0.5 --history-every 0.5 --summary-only --threads 1)
  rollout "${h[@]}" --terrain flat.mp --episodes-per-tile 3 -o h-flat.mp
  rollout "${h[@]}" --terrain stairs.mp --episodes-per-tile 3 -o h-stairs.mp
  rollout "${h[@]}" --terrain stairs.mp --episodes-per-tile 1 -o h-one-stairs.mp
  rollout "${h[@]}" --terrain flat.mp --episodes-per-tile 1 -o h-one-flat.mp
  rollout --controller bezier --terrain flat.mp --episode-length 0.5 --summary-only -o none.mp
  local fit=(--epochs 1 --quiet)
  # The report could not be written (a full disk): exit 0 before, as if all was well.
  run --separate-stderr bash -c "selector-fit ${fit[*]} h-flat.mp h-stairs.mp -o s.selector > /dev/full"
  [ "$status" -eq 1 ] && [ "$stderr" = "selector-fit: <stdout>: write failed: No space left on device" ] ||
    fail "exit $status: $stderr"
  # Two episodes, one held out: the training windows are all of one kind (it wrote a two-class selector).
  expect_runtime_error selector-fit "the training episodes (1 of 2, the rest held out for validation) are all of one" \
    "${fit[@]}" h-one-stairs.mp h-one-flat.mp -o one.selector
  [[ "$stderr" != *"selector-fit: selector-fit:"* ]] || fail "$stderr"
  [ ! -e one.selector ]
  expect_runtime_error selector-fit "none.mp: no history windows to test on" \
    "${fit[@]}" h-flat.mp h-stairs.mp --test none.mp -o t.selector
  [ ! -e t.selector ]
  # A header's control_dt no run gives: 1e308 s wrote a selector with window_s inf (exit 0), 1e-300 s was taken.
  for dt in 1e308 1e-300; do
    /usr/bin/python3 - "$dt" <<'PY'
import msgpack, sys
data = open('h-stairs.mp', 'rb').read()
unpacker = msgpack.Unpacker(raw=False)
unpacker.feed(data)
header = next(unpacker)
header['control_dt'] = float(sys.argv[1])
open('h-dt.mp', 'wb').write(msgpack.packb(header) + data[unpacker.tell():])
PY
    expect_runtime_error selector-fit "h-dt.mp: header: field 'control_dt': expected a control period of 1e-05 to 50 s" \
      "${fit[@]}" h-dt.mp h-flat.mp -o dt.selector
    [ ! -e dt.selector ]
  done
}

@test "metrics curve --plot: a log with no records says so, not that gnuplot failed" {
  # A header and no iteration: a run that stopped before its first.
  python3 -c 'import sys; sys.stdout.buffer.write(bytes([0x84, 0xa6]) + b"format" + bytes([0xaf]) + b"wheely.trainlog" +
    bytes([0xa7]) + b"version" + bytes([0xa3]) + b"1.0" + bytes([0xa8]) + b"producer" + bytes([0xa4]) + b"test" +
    bytes([0xa4]) + b"args" + bytes([0x80]))' > empty.log
  expect_runtime_error metrics "empty.log: no training-log records (iterations) to plot" curve empty.log --plot c.png
  [ ! -e c.png ]
}
