#!/usr/bin/env bats
# The real robot's perturbations (lib/task/settings' perturbation settings): ppo-train, rollout and moe-run take them
# as flags and TOML keys and record them (the policy's and the header's task, the header's args); off, they leave
# every run as it was; each changes an evaluation, seeded; out-of-range values are usage errors.

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies"
  export D="$BATS_FILE_TMPDIR"
  cd "$D"
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 4 -o flat.mp
  terrain-gen --course "flat@3,stairs-up:3,flat@2" -o course.mp
}

setup() {
  cd "$D"
}

# Every perturbation at once, as rollout and moe-run take them.
ALL=(--latency-min 0.005 --latency-max 0.02 --action-lag-max 0.3 --obs-noise true --obs-noise-gaussian true
     --imu-gyro-bias 0.1 --imu-tilt-bias 0.05 --motor-strength-error 0.15 --kp-error 0.15 --kd-error 0.15
     --joint-friction-max 0.2 --joint-damping-max 0.01 --push-robots true --push-impulse true --push-interval 1
     --push-max-vel 0.5)

# The header's task settings of a JSON Lines stream, as "key=value" lines for the perturbations.
task_keys() {
  head -n 1 "$1" | jq -r '.task | to_entries[] | select(.key | test("latency|lag|imu|strength|kp-error|kd-error|joint-|gaussian|impulse")) | "\(.key)=\(.value)"'
}

@test "rollout: without them the header has no perturbation keys; with them it records each, and episodes change" {
  common=(--policy "$P/flat.policy" --terrain flat.mp --episodes-per-tile 2 --episode-length 3 --summary-only --threads 1 --json)
  rollout "${common[@]}" -o clean.jsonl
  [ -z "$(task_keys clean.jsonl)" ]
  run jq -r 'select(.args) | .args | keys[]' clean.jsonl
  refute_output --partial latency
  refute_output --partial push
  rollout "${common[@]}" "${ALL[@]}" -o all.jsonl
  [ "$(task_keys all.jsonl | paste -sd' ')" = "obs-noise-gaussian=true push-impulse=true latency-min=0.005 latency-max=0.02 action-lag-max=0.3 imu-gyro-bias=0.1 imu-tilt-bias=0.05 motor-strength-error=0.15 kp-error=0.15 kd-error=0.15 joint-friction-max=0.2 joint-damping-max=0.01" ]
  [ "$(head -n 1 all.jsonl | jq -c '[.task."push-robots", .task."push-interval", .task."obs-noise", .args."latency-max"]')" = '[true,1,true,"0.02"]' ]
  # The same spawn points (the draws come after them), other episodes; the same seed gives the same bytes.
  [ "$(jq -c 'select(.kind == "episode") | .spawn' clean.jsonl)" = "$(jq -c 'select(.kind == "episode") | .spawn' all.jsonl)" ]
  [ "$(jq -c 'select(.kind == "episode") | .final_pos' clean.jsonl)" != "$(jq -c 'select(.kind == "episode") | .final_pos' all.jsonl)" ]
  rollout "${common[@]}" "${ALL[@]}" --threads 2 -o again.jsonl
  cmp all.jsonl again.jsonl
}

@test "rollout and moe-run: the same settings from a TOML file; moe-run records them" {
  printf 'latency-max = 0.02\nkp-error = 0.1\npush-robots = true\n' > hw.toml
  rollout --policy "$P/flat.policy" --terrain flat.mp --episode-length 2 --summary-only --threads 1 --json \
    --config hw.toml -o toml.jsonl
  [ "$(task_keys toml.jsonl | paste -sd' ')" = "latency-max=0.02 kp-error=0.1" ]
  [ "$(head -n 1 toml.jsonl | jq -c '.task."push-robots"')" = true ]
  moe-run --oracle --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" --default-expert flat \
    --terrain course.mp --episode-length 4 --summary-only --threads 1 --json --config hw.toml --motor-strength-error 0.15 \
    -o moe.jsonl
  [ "$(task_keys moe.jsonl | paste -sd' ')" = "latency-max=0.02 motor-strength-error=0.15 kp-error=0.1" ]
  [ "$(head -n 1 moe.jsonl | jq -c '.args."motor-strength-error"')" = '"0.15"' ]
}

@test "ppo-train: the policy records the perturbations it trained under; rollout keeps them with --domain-randomization" {
  ppo-train -t flat.mp -o hw.policy -n 1 --num-envs 4 --steps-per-env 8 --hidden 8 --threads 1 --seed 3 \
    --latency-max 0.01 --imu-gyro-bias 0.05 --joint-friction-max 0.1 --obs-noise-gaussian true 2> /dev/null
  /usr/bin/python3 -c '
import msgpack, sys
p = msgpack.unpackb(open("hw.policy", "rb").read(), raw=False)
t = p["task"]
assert (t["latency-max"], t["imu-gyro-bias"], t["joint-friction-max"], t["obs-noise-gaussian"]) == (0.01, 0.05, 0.1, True), t
assert "kp-error" not in t and "latency-min" not in t, t
assert p["args"]["latency-max"] == "0.01" and "kp-error" not in p["args"], p["args"]
'
  rollout --policy hw.policy --terrain flat.mp --episode-length 1 --summary-only --threads 1 --json -o clean.jsonl
  [ -z "$(task_keys clean.jsonl)" ]
  rollout --policy hw.policy --terrain flat.mp --episode-length 1 --summary-only --threads 1 --json \
    --domain-randomization --kp-error 0.2 -o kept.jsonl
  [ "$(task_keys kept.jsonl | paste -sd' ')" = "obs-noise-gaussian=true latency-max=0.01 imu-gyro-bias=0.05 kp-error=0.2 joint-friction-max=0.1" ]
}

@test "ppo-train: a run without them writes a policy without their keys" {
  ppo-train -t flat.mp -o plain.policy -n 1 --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 2> /dev/null
  /usr/bin/python3 -c '
import msgpack
p = msgpack.unpackb(open("plain.policy", "rb").read(), raw=False)
for k in ("latency-min", "latency-max", "action-lag-max", "imu-gyro-bias", "imu-tilt-bias", "motor-strength-error",
          "kp-error", "kd-error", "joint-friction-max", "joint-damping-max", "obs-noise-gaussian"):
    assert k not in p["task"] and k not in p["args"], k
'
}
