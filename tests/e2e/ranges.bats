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
  expect_range_error ppo-train "--solver" "${common[@]}" --solver magic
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

@test "ppo-train: every PPO and network number outside its range is a usage error" {
  common=(-t ../flat.mp -o p.policy -n 1 --num-envs 2 --steps-per-env 2 --hidden 8)
  for bad in "--gamma 1.5" "--lambda -1" "--clip 2" "--value-coef 1e308" "--entropy-coef 1e308" "--learning-rate 1e308" \
    "--desired-kl 0" "--max-grad-norm 1e308" "--epochs 1000000000" "--minibatches 0" "--init-std 1e308" \
    "--log-window 0" "--checkpoint-every 0" "--critic-warmup -1" "--steps-per-env 1000000000" "--num-envs 100000000"; do
    # shellcheck disable=SC2086
    expect_range_error ppo-train "${bad%% *}" "${common[@]}" $bad
  done
  # Each number in range, together too large to hold in memory: refused before anything is allocated.
  expect_range_error ppo-train "samples per iteration" -t ../flat.mp -o p.policy --num-envs 65536 --steps-per-env 10000
  expect_range_error ppo-train "at most 16 hidden layers" "${common[@]}" --hidden 8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8,8
}

@test "NaN and the infinities are outside every range: ppo-train's settings and selector-fit's learning rate" {
  common=(-t ../flat.mp -o p.policy -n 1 --num-envs 4 --steps-per-env 2 --hidden 8 --threads 1)
  # CLI11's Range lets NaN through (it compares false with both bounds); these ran, or failed later with exit 1.
  for bad in "--fall-below nan" "--floor-depth nan" "--noise-ang-vel=inf" "--noise-gravity nan" "--noise-heading nan" "--noise-dof-pos nan" \
    "--noise-dof-vel nan" "--noise-level nan" "--gamma nan" "--learning-rate=-inf" "--reward-position nan" \
    "--gate-entropy-coef nan"; do
    # shellcheck disable=SC2086
    expect_range_error ppo-train "expected a finite number" "${common[@]}" $bad
  done
  for bad in nan inf 0 -1; do
    expect_range_error selector-fit "--learning-rate" ../flat.mp --learning-rate=$bad -o s.selector
  done
}

@test "rollout: Bezier gait settings outside their ranges are usage errors" {
  for bad in "--step-length 1" "--step-height 1e308" "--overshoot -1" "--gait-period 1e308" "--duty 2" \
    "--stance-height 5" "--steer-gain 1e308"; do
    # shellcheck disable=SC2086
    expect_range_error rollout "${bad%% *}" --controller bezier --terrain ../flat.mp -o out.mp $bad
  done
}

@test "terrain-gen: sizes outside their ranges, and grids too large to hold, are usage errors" {
  for bad in "--rows 0" "--cols 100000" "--first-level 0" "--tile-size 1e308" "--resolution 0" \
    "--rough-amplitude 1e308" "--rough-cell 1e308" "--preview-pixel 0"; do
    # shellcheck disable=SC2086
    expect_range_error terrain-gen "${bad%% *}" --type flat -o out.mp $bad
  done
  expect_range_error terrain-gen "--course-width" --course flat@4 --course-width 1e308 -o out.mp
  # 10 x 1000 stair tiles of 20 m (18 steps and 2 strips each): every number in range, 200,000 boxes in all.
  expect_range_error terrain-gen "more than 100000" --type stairs --direction up --rows 10 --cols 1000 --tile-size 20 -o out.mp
}

@test "wheely-sim: a spawn far off on the plane is a usage error, not an abort inside ODE" {
  expect_range_error wheely-sim "--spawn '1e308,0': expected X and Y within 1e6 m" --spawn 1e308,0 -o out.mp
  expect_range_error wheely-sim "--spawn" --spawn 0,-2e6 -o out.mp
  run wheely-sim --spawn 1e6,0 --duration 0.1 -o out.mp
  assert_success
}

@test "rollout and moe-run: episode counts and spans in seconds have bounds, checked before any episode runs" {
  # 1e308 s overflowed the conversion to control steps: one-step windows and episodes, exit 0; 1e9 episodes a
  # tile never ended.
  expect_range_error rollout "--history '1e+308': expected a window of more than 0 and at most 60 seconds" \
    --controller bezier --terrain ../flat.mp --history 1e308 --history-every 1 -o out.mp
  expect_range_error rollout "--history-every '1e+308'" --controller bezier --terrain ../flat.mp --history-every 1e308 -o out.mp
  expect_range_error rollout "--episode-length '1e+308': expected 0.02 to 3600 seconds" \
    --controller bezier --terrain ../flat.mp --episode-length 1e308 -o out.mp
  expect_range_error rollout "--episodes-per-tile: expected 1 to 100000, got 1000000000" \
    --controller bezier --terrain ../flat.mp --episodes-per-tile 1000000000 -o out.mp
  # Past the count's type CLI11 said "Could not convert: --episodes-per-tile = 1000...", past a range "Value 99999
  # not in range 1 to 1000".
  expect_range_error rollout "--episodes-per-tile: expected 1 to 100000, got '100000000000000000000'" \
    --controller bezier --terrain ../flat.mp --episodes-per-tile 100000000000000000000 -o out.mp
  expect_range_error terrain-gen "--rows: expected 1 to 1000, got 99999 (see terrain-gen --help)" --type flat --rows 99999 -o out.mp
  expect_range_error terrain-gen "--tile-size: expected 0.001 to 1000, got 5000" --type flat --tile-size 5000 -o out.mp
  local P="$ROOT/share/policies"
  for span in --select-every --min-dwell --blend --smooth; do
    expect_range_error moe-run "$span: expected at most 3600 seconds" --oracle --expert flat="$P/flat.policy" \
      --terrain ../flat.mp --episode-length 1 $span 1e308 -o out.mp
  done
  expect_range_error moe-run "--history" --oracle --expert flat="$P/flat.policy" --terrain ../flat.mp \
    --history 1e308 --history-every 1 -o out.mp
}

@test "a 100 kB value is echoed cut to 80 characters, in one line" {
  local huge
  huge=$(head -c 100000 /dev/zero | tr '\0' '7')
  expect_range_error wheely-sim "--spawn '${huge:0:80}... (100000 bytes)': expected centre, random, or X,Y" \
    --spawn "$huge" -o out.mp
  [ "${#stderr}" -lt 300 ] || fail "wheely-sim: ${#stderr} characters"
  expect_range_error rollout "${huge:0:80}... (100001 bytes)" --controller bezier --terrain ../flat.mp \
    --history "${huge}x" -o out.mp
  [ "${#stderr}" -lt 300 ] || fail "rollout: ${#stderr} characters"
  expect_range_error terrain-gen "${huge:0:80}... (100000 bytes)" --course "$huge" -o out.mp
  [ "${#stderr}" -lt 300 ] || fail "terrain-gen: ${#stderr} characters"
}

@test "values are taken as written: no empty value, booleans true or false, seeds that do not wrap, ranged counts" {
  common=(-t ../flat.mp -o p.policy -n 1 --num-envs 4 --steps-per-env 2 --hidden 8 --threads 1)
  # An empty value became 0 or the default, -o '' meant stdout; 2 and yes were true; -1 and 1e20 wrapped.
  expect_range_error terrain-gen "--output: expected a value, got an empty string" --type flat -o ''
  expect_range_error rollout "--seed: expected a value, got an empty string" --controller bezier --terrain ../flat.mp \
    --seed '' -o out.mp
  expect_range_error ppo-train "--gamma: " "${common[@]}" --gamma ''
  expect_range_error ppo-train "--normalize-obs: expected true or false, got '2'" "${common[@]}" --normalize-obs 2
  expect_range_error ppo-train "--curriculum: expected true or false, got 'yes'" "${common[@]}" --curriculum yes
  # A flag given a value: 2 set it, -1, 0 and no unset it, from a TOML file too.
  expect_range_error ppo-train "--json: expected true or false (or no value), got '2'" "${common[@]}" --json=2
  expect_range_error rollout "--summary-only: expected true or false (or no value), got '0'" --controller bezier \
    --terrain ../flat.mp --summary-only=0 -o out.mp
  expect_range_error wheely-sim "--no-self-collision: expected true or false (or no value), got '2'" \
    --no-self-collision=2 -o out.mp
  for value in 2 '"yes"'; do
    printf 'summary-only = %s\n' "$value" > ../flag.toml
    expect_range_error rollout "--summary-only: expected true or false (or no value), got '${value//\"/}'" \
      --controller bezier --terrain ../flat.mp --config ../flag.toml -o out.mp
  done
  ppo-train --help | grep -q -- "--normalize-obs BOOLEAN=true" || fail "--help: $(ppo-train --help | grep -- --normalize-obs)"
  expect_range_error ppo-train "--seed: expected a whole number 0 to 18446744073709551615, got '-1'" "${common[@]}" --seed -1
  expect_range_error terrain-gen "--seed: expected a whole number 0 to 18446744073709551615, got '1e20'" \
    --type rough --direction up --seed 1e20 -o out.mp
  expect_range_error wheely-sim "--seed: expected a whole number 0 to 18446744073709551615, got 100000000000000000000" \
    --seed 100000000000000000000 -o out.mp
  # metrics: episodes from 0, bins of a hundredth of a second to an hour (-1 and NaN gave the totals, 1e-300 bins
  # printed garbage).
  expect_range_error metrics "--episode: expected 0 to 9223372036854775807, got -5" series -e -5 ../flat.mp
  for bin in -1 nan 1e-300 0; do
    expect_range_error metrics "--bin: expected" selection --bin "$bin" ../flat.mp
  done
  # selector-fit's counts and sizes, wheely-sim's heading and wheel speed.
  for bad in "--threads 0" "--threads 1000" "--rate 1e308" "--rate 0" "--conv-kernel 0" "--conv-stride 100000000" \
    "--conv-channels -1" "--conv-hidden 0" "--mlp-hidden 8,0" "--epochs 0" "--patience 1e9" "--batch 0"; do
    # shellcheck disable=SC2086
    expect_range_error selector-fit "${bad%% *}: expected" ../flat.mp -o s.selector $bad
  done
  expect_range_error wheely-sim "--heading '1e308': expected radians, -6.28319 to 6.28319, or strip" --heading 1e308 -o out.mp
  expect_range_error wheely-sim "--wheel-speed: expected -1000 to 1000" --mode drive --wheel-speed 1e308 -o out.mp
  run wheely-sim --heading -3.14 --mode drive --wheel-speed -20 --seed 007 --duration 0.1 -o out.mp
  assert_success
}

@test "metrics curve --fields FIELDS LOG: the log stays an input, as the synopsis has it" {
  ppo-train -t ../flat.mp -o p.policy -l run.log -n 2 --num-envs 4 --steps-per-env 2 --hidden 8 --threads 1 2> /dev/null
  # --fields took every word after it: the log's name became a field and the report read stdin.
  run --separate-stderr timeout 20 metrics curve --fields kl,mean_reward run.log -f csv < /dev/null
  assert_success
  [ "$(head -n 1 <<< "$output")" = "run,iteration,kl,mean_reward" ] || fail "$output"
  [ "$(wc -l <<< "$output")" -eq 3 ] || fail "$output"
}

@test "the perturbations: NaN, negative and too large values are usage errors in ppo-train, rollout and moe-run" {
  local P="$ROOT/share/policies"
  common=(-t ../flat.mp -o p.policy -n 1 --num-envs 2 --steps-per-env 2 --hidden 8 --threads 1)
  for bad in "--latency-max nan" "--latency-min -0.01" "--latency-max 0.5" "--action-lag-max 1" "--imu-gyro-bias 2" \
    "--imu-tilt-bias -1" "--motor-strength-error 0.95" "--kp-error nan" "--kd-error inf" "--joint-friction-max 11" \
    "--joint-damping-max -1" "--obs-noise-gaussian yes"; do
    # shellcheck disable=SC2086
    expect_range_error ppo-train "${bad%% *}" "${common[@]}" $bad
    # shellcheck disable=SC2086
    expect_range_error rollout "${bad%% *}" --policy "$P/flat.policy" --terrain ../flat.mp -o out.mp $bad
  done
  expect_range_error moe-run "--latency-max" --oracle --expert flat="$P/flat.policy" --terrain ../flat.mp \
    --latency-max 1e308 -o out.mp
  expect_range_error rollout "latency-min <= latency-max" --policy "$P/flat.policy" --terrain ../flat.mp \
    --latency-min 0.02 --latency-max 0.01 -o out.mp
  expect_range_error ppo-train "latency-min <= latency-max" "${common[@]}" --latency-min 0.02
  mkdir -p ../cfg && printf 'kp-error = 2\n' > ../cfg/hw.toml
  expect_range_error rollout "--kp-error" --policy "$P/flat.policy" --terrain ../flat.mp --config ../cfg/hw.toml -o out.mp
  expect_range_error ppo-train "--kp-error" "${common[@]}" --config ../cfg/hw.toml
}
