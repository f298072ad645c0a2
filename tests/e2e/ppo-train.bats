#!/usr/bin/env bats
# ppo-train end to end: outputs, determinism, exact resume after an interruption, errors, and a short run that learns.

load test_helper

setup() {
  T="$BATS_TEST_TMPDIR"
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o "$T/flat.mp"
  SMALL=(--num-envs 8 --steps-per-env 8 --hidden 32,32 --wheel-action-scale 5 --episode-length 4 --threads 2 --seed 3)
}

# The log without its timing fields (wall-clock, different on every run).
log_values() {
  jq -c 'del(.samples_per_second, .time_physics, .time_inference, .time_learning, .time_total, .args)' "$1"
}

@test "writes a policy and one log record per iteration" {
  run ppo-train -t "$T/flat.mp" -o "$T/p.policy" -l "$T/log.jsonl" --json -n 3 "${SMALL[@]}"
  assert_success
  [ -s "$T/p.policy" ]
  [ "$(head -n 1 "$T/log.jsonl" | jq -r .format)" = "wheely.trainlog" ]
  [ "$(records "$T/log.jsonl" | wc -l)" -eq 3 ]
  for f in iteration mean_reward success_rate mean_level mean_episode_length value_loss surrogate_loss kl learning_rate \
           samples_per_second time_physics time_inference time_learning; do
    [ "$(records "$T/log.jsonl" | tail -n 1 | jq "has(\"$f\")")" = true ] || fail "log lacks $f"
  done
  # Table I (4), our two shaping terms (progress, turn) and the six regularisers, each logged separately
  [ "$(records "$T/log.jsonl" | tail -n 1 | jq '.reward_terms | keys | length')" -eq 12 ]
}

@test "same seed and threads: identical policy bytes and log values" {
  mkdir "$T/a" "$T/b"
  (cd "$T/a" && ppo-train -t ../flat.mp -o p.policy -l log.jsonl --json -n 2 "${SMALL[@]}")
  (cd "$T/b" && ppo-train -t ../flat.mp -o p.policy -l log.jsonl --json -n 2 "${SMALL[@]}")
  cmp "$T/a/p.policy" "$T/b/p.policy"
  diff <(log_values "$T/a/log.jsonl") <(log_values "$T/b/log.jsonl")
}

@test "resume from a checkpoint reproduces the uninterrupted run exactly" {
  ppo-train -t "$T/flat.mp" -o "$T/full.policy" -l "$T/full.jsonl" --json -n 4 "${SMALL[@]}"
  ppo-train -t "$T/flat.mp" -o "$T/part.policy" -l "$T/part.jsonl" --json -n 2 --checkpoint "$T/ck" "${SMALL[@]}"
  [ -s "$T/ck" ]
  ppo-train -t "$T/flat.mp" -o "$T/part.policy" -l "$T/part.jsonl" --json -n 4 --checkpoint "$T/ck" --resume "$T/ck" "${SMALL[@]}"
  diff <(log_values "$T/full.jsonl") <(log_values "$T/part.jsonl")
  # The policies differ only in their recorded command lines.
  [ "$(records "$T/part.jsonl" | wc -l)" -eq 4 ]
}

@test "SIGINT writes a checkpoint and the policy, exits 130, and the run resumes" {
  ppo-train -t "$T/flat.mp" -o "$T/s.policy" -l "$T/s.jsonl" --json -n 1000 --checkpoint "$T/s.ck" "${SMALL[@]}" 2>"$T/err" &
  pid=$!
  # Until its first checkpoint the log is a temporary file: wait for the progress lines instead.
  for _ in $(seq 300); do [ "$(grep -c '^it ' "$T/err")" -ge 2 ] && break; sleep 0.2; done
  kill -INT "$pid"
  code=0
  wait "$pid" || code=$?
  [ "$code" -eq 130 ] || fail "exit status $code, expected 130"
  [ -s "$T/s.ck" ] && [ -s "$T/s.policy" ]
  grep -q "stopped by signal 2" "$T/err"
  done_iterations=$(records "$T/s.jsonl" | wc -l)
  # A run stopped by a signal finishes its log: the end record counts its iterations.
  [ "$(tail -n 1 "$T/s.jsonl")" = "{\"end_of_stream\":true,\"records\":$done_iterations}" ]
  run ppo-train -t "$T/flat.mp" -o "$T/s.policy" -l "$T/s.jsonl" --json -n $((done_iterations + 1)) --checkpoint "$T/s.ck" \
    --resume "$T/s.ck" "${SMALL[@]}"
  assert_success
  [ "$(records "$T/s.jsonl" | wc -l)" -eq $((done_iterations + 1)) ]
  [ "$(records "$T/s.jsonl" | tail -n 1 | jq .iteration)" -eq $((done_iterations + 1)) ]
}

@test "errors: usage exit 2, runtime exit 1, one line each, no policy left behind" {
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/x.policy" --num-envs 0
  [ "$status" -eq 2 ]; [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/x.policy" --hidden 32,abc
  [ "$status" -eq 2 ]; [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]
  run --separate-stderr ppo-train -t "$T/none.mp" -o "$T/x.policy"
  [ "$status" -eq 1 ]; [[ "$stderr" == *"none.mp"* ]]
  printf 'garbage' > "$T/bad.ck"
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/x.policy" --resume "$T/bad.ck" "${SMALL[@]}"
  [ "$status" -eq 1 ]; [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ]; [[ "$stderr" == *"bad.ck"* ]]
  [ ! -e "$T/x.policy" ]
  terrain-gen --course "flat@2" -o "$T/course.mp"
  run --separate-stderr ppo-train -t "$T/course.mp" -o "$T/x.policy"
  [ "$status" -eq 2 ]
}

@test "several grids: robots spread over the kinds, one curriculum each, and the run resumes exactly" {
  terrain-gen --type stairs --direction down --rows 2 --cols 1 --tile-size 3 -o "$T/sd.mp"
  ppo-train -t "$T/flat.mp" -t "$T/sd.mp" -o "$T/m.policy" -l "$T/m.jsonl" --json -n 3 "${SMALL[@]}"
  [ "$(head -n 1 "$T/m.jsonl" | jq -c .terrains)" = '["flat","stairs-down"]' ]
  [ "$(records "$T/m.jsonl" | tail -n 1 | jq -c '.mean_level_by_terrain | keys')" = '["flat","stairs-down"]' ]
  # flat.mp has one row: its robots stay on level 1; stairs-down's four robots started on levels 1 and 2
  [ "$(records "$T/m.jsonl" | tail -n 1 | jq .mean_level_by_terrain.flat)" = 1 ]
  ppo-train -t "$T/flat.mp" -t "$T/sd.mp" -o "$T/p.policy" -l "$T/p.jsonl" --json -n 1 --checkpoint "$T/ck" "${SMALL[@]}"
  ppo-train -t "$T/flat.mp" -t "$T/sd.mp" -o "$T/p.policy" -l "$T/p.jsonl" --json -n 3 --resume "$T/ck" "${SMALL[@]}"
  diff <(log_values "$T/m.jsonl") <(log_values "$T/p.jsonl")
  # a checkpoint of two grids does not resume on one
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/q.policy" -n 4 --resume "$T/ck" "${SMALL[@]}"
  [ "$status" -eq 1 ]; [[ "$stderr" == *"grids"* ]]
  run --separate-stderr ppo-train -t "$T/flat.mp" -t "$T/flat.mp" -o "$T/q.policy" -n 1 "${SMALL[@]}"
  [ "$status" -eq 2 ]; [[ "$stderr" == *"second grid of kind flat"* ]]
}

@test "--init-policy: the actor starts from the file and stays it through the critic warm-up" {
  ppo-train -t "$T/flat.mp" -o "$T/base.policy" -n 2 "${SMALL[@]}"
  ppo-train -t "$T/flat.mp" -o "$T/warm.policy" -n 2 --init-policy "$T/base.policy" --critic-warmup 2 "${SMALL[@]}"
  ppo-train -t "$T/flat.mp" -o "$T/moved.policy" -n 2 --init-policy "$T/base.policy" "${SMALL[@]}"
  ep() { rollout --policy "$1" --terrain "$T/flat.mp" --episodes-per-tile 2 --seed 5 --episode-length 4 --json |
         jq -c 'select(.kind == "episode") | del(.controller)'; }
  # Same actor: the same episodes; once the actor learns, they differ.
  diff <(ep "$T/base.policy") <(ep "$T/warm.policy")
  diff -q <(ep "$T/base.policy") <(ep "$T/moved.policy") >/dev/null && fail "the actor did not move after the warm-up"
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/x.policy" -n 1 --init-policy "$T/base.policy" \
    --num-envs 8 --wheel-action-scale 5 --hidden 16
  [ "$status" -eq 2 ]; [[ "$stderr" == *"base.policy"*"--hidden"* ]]
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/x.policy" -n 1 --critic-warmup 2 "${SMALL[@]}"
  [ "$status" -eq 2 ]
}

@test "--privileged-critic: the policy stays blind and runs as any; a checkpoint resumes only with the flag" {
  ppo-train -t "$T/flat.mp" -o "$T/blind.policy" -n 2 "${SMALL[@]}"
  ppo-train -t "$T/flat.mp" -o "$T/priv.policy" -n 2 --privileged-critic --checkpoint "$T/ck" "${SMALL[@]}"
  # The critic learns from more, so the actor's updates differ; the file holds the actor alone and says how.
  cmp -s "$T/blind.policy" "$T/priv.policy" && fail "the privileged critic changed nothing"
  /usr/bin/python3 -c 'import msgpack, sys
p = msgpack.unpackb(open(sys.argv[1], "rb").read(), raw=False)
assert p["training"]["privileged_critic"] is True, p["training"]
assert p["actor"]["inputs"] == 52, p["actor"]["inputs"]' "$T/priv.policy"
  run rollout --policy "$T/priv.policy" --terrain "$T/flat.mp" --episodes-per-tile 1 --episode-length 1 --summary-only
  assert_success
  run --separate-stderr ppo-train -t "$T/flat.mp" -o "$T/q.policy" -n 3 --resume "$T/ck" "${SMALL[@]}"
  [ "$status" -eq 1 ]; [[ "$stderr" == *"--privileged-critic"* ]]
  [ ! -e "$T/q.policy" ]
}

@test "smoke: a short run on flat ground learns to reach the goal (success and reward rise past thresholds)" {
  # The shipped expert settings on a small problem: 128 robots, 60 iterations, 3 m tiles (goal about 2.4 m
  # away, up to 1.2 m off the spawn's centre line), 8 s episodes, a 0.3 m goal. Deterministic for the seed and
  # thread count: success 0 at iteration 10, past 50 % from iteration 57 (62 % at 60, 95 % at 80), the run that
  # fits the thresholds in the fewest iterations; about 70 s of one core. (This early policy still leans on its
  # exploration noise: its mean action, which rollout runs, drives too slowly to reach the goal in 8 s. The
  # shipped expert trains 300 iterations.)
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o "$T/flat3.mp"
  ppo-train --config "$BATS_TEST_DIRNAME/../../share/configs/expert.toml" -t "$T/flat3.mp" -o "$T/smoke.policy" \
    -l "$T/smoke.jsonl" --json -n 60 --threads 2 --num-envs 128 --seed 1 \
    --episode-length 8 --success-radius 0.3 --position-radius 0.3
  log() { records "$T/smoke.jsonl" | jq -s "$1"; }
  first_reward=$(log '[.[:5][].mean_step_reward] | add / 5')
  last_reward=$(log '[.[-5:][].mean_step_reward] | add / 5')
  first_success=$(log '.[9].success_rate')
  last_success=$(log '.[-1].success_rate')
  echo "mean step reward: first 5 iterations $first_reward, last 5 $last_reward"
  echo "success rate (last 200 episodes): iteration 10 $first_success, iteration 60 $last_success"
  jq -n --argjson a "$first_reward" --argjson b "$last_reward" '$b - $a >= 0.01' | grep -q true || fail "reward rose by less than 0.01"
  jq -n --argjson a "$first_success" '$a <= 0.05' | grep -q true || fail "already succeeding at iteration 10?"
  jq -n --argjson b "$last_success" '$b >= 0.5' | grep -q true || fail "success rate under 50 % after 60 iterations"
}
