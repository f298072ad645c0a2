#!/usr/bin/env bats
# rollout and moe-run --engine mujoco end to end: the same episodes in MuJoCo where the build has it (skipped, with
# the reason, where it does not), the one-line refusal where it does not, and ODE's headers left as they were;
# scripts/sim2sim.sh on a few episodes of another robot's policy and levels.

load test_helper

setup() {
  enter_run_dir
  [ -f ../flat.mp ] || terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o ../flat.mp
}

# Whether this build has the MuJoCo engine (rollout says so when asked for it).
have_mujoco() {
  ! rollout --controller bezier --terrain ../flat.mp --episode-length 0.02 --engine mujoco -o /dev/null 2>&1 |
    grep -q "this build has no MuJoCo"
}

@test "rollout --engine mujoco: a build without MuJoCo refuses it in one line, exit 2" {
  have_mujoco && skip "this build has MuJoCo"
  run --separate-stderr rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --engine mujoco \
    -o out.mp
  [ "$status" -eq 2 ] || fail "exit $status, expected 2 ($stderr)"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "expected one line: $stderr"
  local want="rollout: --engine 'mujoco': this build has no MuJoCo"
  assert_equal "$stderr" "$want (install libmujoco-dev and configure again with CMake)"
  [ ! -e out.mp ]
}

@test "rollout --engine mujoco: seconds of a policy's episodes in MuJoCo, the engine in the header" {
  have_mujoco || skip "this build has no MuJoCo (libmujoco-dev not found when it was configured)"
  rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episodes-per-tile 2 --episode-length 3 \
    --seed 4 --threads 1 --engine mujoco --json -o mj.jsonl
  run jq -r '[.engine, (.engine_version | test("^2\\.")), .args.engine] | @tsv' <(head -n 1 mj.jsonl)
  assert_output "$(printf 'mujoco\ttrue\tmujoco')"
  [ "$(jq -s '[.[] | select(.kind == "episode")] | length' mj.jsonl)" -eq 4 ]
  # Every step a finite state on the tile, the robot up on its wheels (base above 5 cm) until its episode ends.
  run jq -s '[.[] | select(.kind == "step") | .base_pos[2] | select(isinfinite or isnan or . < 0.05)] | length' mj.jsonl
  assert_output 0
  run jq -s '[.[] | select(.kind == "episode") | .end] | map(. == "success" or . == "fall" or . == "timeout") | all' \
    mj.jsonl
  assert_output true
  # The same episodes and spawns as in ODE: the seeds and spawn points match, the physics need not.
  rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episodes-per-tile 2 --episode-length 3 \
    --seed 4 --threads 1 --summary-only --json -o ode.jsonl
  diff <(jq -c 'select(.kind == "episode") | [.seed, .spawn, .goal]' ode.jsonl) \
    <(jq -c 'select(.kind == "episode") | [.seed, .spawn, .goal]' mj.jsonl)
  run jq -r '(has("engine")), (.args | has("engine"))' <(head -n 1 ode.jsonl)
  assert_output "$(printf 'false\nfalse')"
  # Its output does not depend on the thread count either.
  rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episodes-per-tile 2 --episode-length 3 \
    --seed 4 --threads 2 --engine mujoco --json -o mj2.jsonl
  cmp mj.jsonl mj2.jsonl
}

@test "moe-run --engine mujoco: the oracle's experts in MuJoCo, settings recorded" {
  have_mujoco || skip "this build has no MuJoCo (libmujoco-dev not found when it was configured)"
  moe-run --oracle --expert flat="$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episodes-per-tile 1 \
    --episode-length 2 --seed 5 --summary-only --engine mujoco --mujoco solref-time=0.02 --json -o moe.jsonl
  run jq -r '[.engine, .engine_settings] | @tsv' <(head -n 1 moe.jsonl)
  assert_output "$(printf 'mujoco\tsolref-time=0.02')"
  [ "$(jq -s '[.[] | select(.kind == "episode")] | length' moe.jsonl)" -eq 2 ]
}

@test "--engine and --mujoco: bad values exit 2 with one line" {
  expect_error 2 rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --engine bullet
  expect_error 2 rollout --policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --mujoco condim=4
  have_mujoco || skip "the --mujoco values need a build with MuJoCo"
  local flat=(--policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp)
  expect_error 2 rollout "${flat[@]}" --engine mujoco --mujoco condim=2.5
  expect_error 2 rollout "${flat[@]}" --engine mujoco --mujoco stiff=1
  expect_error 2 moe-run --oracle --expert flat="$ROOT/share/policies/flat.policy" --terrain ../flat.mp --engine ode2
}

@test "rollout/moe-run --engine mujoco: the actuator perturbations it does not model are refused in one line, exit 2" {
  have_mujoco || skip "this build has no MuJoCo (libmujoco-dev not found when it was configured)"
  local flat=(--policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episode-length 1 --engine mujoco)
  for p in "--latency-max 0.01" "--action-lag-max 0.3" "--motor-strength-error 0.1" "--kp-error 0.1" \
    "--kd-error 0.1" "--joint-friction-max 0.2" "--joint-damping-max 0.01"; do
    # shellcheck disable=SC2086 # the flag and its value
    expect_error 2 rollout "${flat[@]}" $p
    assert_equal "$stderr" "rollout: --engine mujoco does not model ${p%% *} yet"
  done
  expect_error 2 moe-run --oracle --expert flat="$ROOT/share/policies/flat.policy" --terrain ../flat.mp \
    --episode-length 1 --engine mujoco --kp-error 0.1
  assert_equal "$stderr" "moe-run: --engine mujoco does not model --kp-error yet"
}

@test "rollout --engine mujoco: pushes, impulses, observation noise and the IMU's biases act as in ODE" {
  have_mujoco || skip "this build has no MuJoCo (libmujoco-dev not found when it was configured)"
  local run=(--policy "$ROOT/share/policies/flat.policy" --terrain ../flat.mp --episodes-per-tile 1 --episode-length 2
             --seed 4 --threads 1 --summary-only --engine mujoco --json)
  rollout "${run[@]}" -o clean.jsonl
  rollout "${run[@]}" --push-robots true --push-impulse true --push-interval 0.5 --push-max-vel 0.5 \
    --obs-noise true --imu-gyro-bias 0.1 --imu-tilt-bias 0.05 -o pushed.jsonl
  run jq -r '[.task."push-impulse", .task."imu-gyro-bias"] | @tsv' <(head -n 1 pushed.jsonl)
  assert_output "$(printf 'true\t0.1')"
  ! cmp -s <(jq -c 'select(.kind == "episode") | .final_pos' clean.jsonl) \
    <(jq -c 'select(.kind == "episode") | .final_pos' pushed.jsonl)
}

@test "sim2sim.sh: a policy folder and a levels table of its own, the grid terrain-gen's, the table's row from its runs" {
  local build engines=ode
  build="$(cd "$(dirname "$(command -v rollout)")/.." && pwd)"
  have_mujoco && engines="ode mujoco"
  ENGINES="$engines" POLICIES=stairs-up SHARD=0/200 POLICY_DIR="$ROOT/share/policies/go2w" \
    LEVELS="$ROOT/share/terrains/go2w-levels.csv" PYTHON=/usr/bin/python3 \
    run --separate-stderr "$ROOT/scripts/sim2sim.sh" "$build" out
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  terrain-gen --type stairs --direction up --levels "$ROOT/share/terrains/go2w-levels.csv" --rows 10 --cols 2 \
    --seed 6101 -o want.mp
  cmp out/grid-stairs-up.mp want.mp
  # Shard 0 of 200 of the grid's 1,000 episodes: 5, by Go2-W's policy (the robot its file names).
  [ "$(metrics success out/stairs-up-stairs-up-ode.rollout --by controller -f csv | tail -n 1 | cut -d, -f2)" = 5 ]
  local row
  row=$(grep '^| stairs-up |' <<< "$output")
  [[ "$row" == "| stairs-up | stairs-up | "*"; 5 | "* ]] || fail "row: $row"
  if [ "$engines" = ode ]; then [[ "$row" == *"| not run |  |" ]] || fail "row: $row"; fi
}
