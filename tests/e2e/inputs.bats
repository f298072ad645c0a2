#!/usr/bin/env bats
# Hostile inputs end in one line and exit 1, never a crash or a shorter run: cut action streams, URDFs with a
# link cycle or bad XML, checkpoints of another run.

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

@test "a URDF with a link cycle or a link with two parents is an error in every program, not a crash" {
  # A fixed joint from the front-left wheel back up to its own hip closes a cycle (the loader recursed without end).
  sed 's|</robot>|<joint name="loop" type="fixed"><parent link="FL_wheel"/><child link="FL_hip"/></joint></robot>|' \
    "$ROOT/robots/wheely.urdf" > cycle.urdf
  # One to the front-right hip gives that hip two parents (it was loaded twice).
  sed 's|</robot>|<joint name="loop" type="fixed"><parent link="FL_wheel"/><child link="FR_hip"/></joint></robot>|' \
    "$ROOT/robots/wheely.urdf" > twice.urdf
  expect_runtime_error wheely-sim "cycle.urdf: link 'FL_hip' has two parents (joints 'FL_HU' and 'loop')" \
    --robot cycle.urdf -o out.mp
  expect_runtime_error wheely-sim "twice.urdf: link 'FR_hip' has two parents (joints 'loop' and 'FR_HU')" \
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
