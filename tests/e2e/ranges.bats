#!/usr/bin/env bats
# Every numeric setting has a physical range: outside it, flags and TOML keys exit 2 with one line naming the
# option (no crash inside ODE, no run that never ends), and thread counts are capped.

load test_helper

setup() {
  enter_run_dir
  [ -f ../flat.mp ] || terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o ../flat.mp
}

# Usage error: exit 2, one line on stderr naming the program and containing $2, and no output file left.
expect_range_error() {
  local program=$1 what=$2
  shift 2
  run --separate-stderr timeout 60 "$program" "$@"
  [ "$status" -eq 2 ] || fail "$program $*: exit $status, expected 2 (stderr: $stderr)"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$program $*: expected one line, got: $stderr"
  [[ "$stderr" == "$program: "*"$what"* ]] || fail "$program $*: message lacks '$what': $stderr"
  [ -z "$(ls)" ] || fail "$program $*: left $(ls)"
}

@test "wheely-sim: absurd masses, gains and durations are usage errors" {
  expect_range_error wheely-sim "--added-mass" --added-mass 1e308 -o out.mp
  expect_range_error wheely-sim "--added-mass" --added-mass -1 -o out.mp
  expect_range_error wheely-sim "--wheel-kp" --wheel-kp 1e308 -o out.mp
  expect_range_error wheely-sim "--leg-kd" --leg-kd 1e308 -o out.mp
  expect_range_error wheely-sim "--dt" --dt 1 -o out.mp
  expect_range_error wheely-sim "--duration" --duration 1e308 -o out.mp
  run wheely-sim --wheel-kp 100 --added-mass 2 --duration 0.1 -o out.mp
  assert_success
}

@test "ppo-train: absurd simulation and task settings are usage errors, from flags and from TOML" {
  common=(-t ../flat.mp -o p.policy -n 1 --num-envs 2 --steps-per-env 2 --hidden 8)
  expect_range_error ppo-train "--gravity" "${common[@]}" --gravity 1e308
  expect_range_error ppo-train "--added-mass-max" "${common[@]}" --added-mass-max 1e308
  expect_range_error ppo-train "--episode-length" "${common[@]}" --episode-length 1e308
  expect_range_error ppo-train "--reward-position" "${common[@]}" --reward-position 1e308
  mkdir ../cfg && printf 'wheel-kp = 1e308\n' > ../cfg/bad.toml
  expect_range_error ppo-train "--wheel-kp" "${common[@]}" --config ../cfg/bad.toml
}

@test "thread counts are capped with a clear message" {
  expect_range_error rollout "expected 0 (every core) to 256" --controller bezier --terrain ../flat.mp \
    --threads 100000 -o out.mp
  expect_range_error rollout "expected 0 (every core) to 256" --controller bezier --terrain ../flat.mp --threads 20000 -o out.mp
  expect_range_error ppo-train "expected 0 (every core) to 256" -t ../flat.mp -o p.policy --threads 20000
  expect_range_error rollout "--threads" --controller bezier --terrain ../flat.mp --threads -1 -o out.mp
}
