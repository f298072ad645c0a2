#!/usr/bin/env bats
# ppo-train end to end: outputs, determinism, exact resume after an interruption, errors, and a short run that learns.

bats_require_minimum_version 1.5.0
load '/usr/lib/bats/bats-support/load'
load '/usr/lib/bats/bats-assert/load'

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
  [ "$(tail -n +2 "$T/log.jsonl" | wc -l)" -eq 3 ]
  for f in iteration mean_reward success_rate mean_level mean_episode_length value_loss surrogate_loss kl learning_rate \
           samples_per_second time_physics time_inference time_learning; do
    [ "$(tail -n 1 "$T/log.jsonl" | jq "has(\"$f\")")" = true ] || fail "log lacks $f"
  done
  # Table I (4), our two shaping terms (progress, turn) and the six regularisers, each logged separately
  [ "$(tail -n 1 "$T/log.jsonl" | jq '.reward_terms | keys | length')" -eq 12 ]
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
  [ "$(tail -n +2 "$T/part.jsonl" | wc -l)" -eq 4 ]
}

@test "SIGINT writes a checkpoint and the policy, exits 130, and the run resumes" {
  ppo-train -t "$T/flat.mp" -o "$T/s.policy" -l "$T/s.jsonl" --json -n 1000 --checkpoint "$T/s.ck" "${SMALL[@]}" 2>"$T/err" &
  pid=$!
  for _ in $(seq 300); do [ -f "$T/s.jsonl" ] && [ "$(wc -l < "$T/s.jsonl")" -ge 2 ] && break; sleep 0.2; done
  kill -INT "$pid"
  code=0
  wait "$pid" || code=$?
  [ "$code" -eq 130 ] || fail "exit status $code, expected 130"
  [ -s "$T/s.ck" ] && [ -s "$T/s.policy" ]
  grep -q "stopped by signal 2" "$T/err"
  done_iterations=$(tail -n +2 "$T/s.jsonl" | wc -l)
  run ppo-train -t "$T/flat.mp" -o "$T/s.policy" -l "$T/s.jsonl" --json -n $((done_iterations + 1)) --checkpoint "$T/s.ck" \
    --resume "$T/s.ck" "${SMALL[@]}"
  assert_success
  [ "$(tail -n +2 "$T/s.jsonl" | wc -l)" -eq $((done_iterations + 1)) ]
  [ "$(tail -n 1 "$T/s.jsonl" | jq .iteration)" -eq $((done_iterations + 1)) ]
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

@test "smoke: a short run on flat ground learns (its reward per step rises past a threshold)" {
  # 64 robots, 30 iterations, a 3 m tile (goal about 2 m away), 8 s episodes and a lenient 0.6 m goal, with the
  # proximity term scaled up so progress pays within PPO's horizon. Deterministic for the seed and thread count.
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o "$T/flat3.mp"
  ppo-train -t "$T/flat3.mp" -o "$T/smoke.policy" -l "$T/smoke.jsonl" --json -n 30 --threads 2 --num-envs 64 --seed 1 \
    --wheel-action-scale 5 --episode-length 8 --success-radius 0.6 --position-radius 0.6 --init-std 0.5 \
    --minibatches 2 --desired-kl 0.02 --reward-proximity 2 --reward-heading 0.2
  first=$(tail -n +2 "$T/smoke.jsonl" | jq -s '[.[:5][].mean_step_reward] | add / 5')
  last=$(tail -n +2 "$T/smoke.jsonl" | jq -s '[.[-5:][].mean_step_reward] | add / 5')
  echo "mean step reward: first 5 iterations $first, last 5 $last"
  # The proximity term dominates: the robots learn to close the distance to the goal (measured: -0.086 -> -0.072).
  # Reaching the goal within this budget is not yet reliable (issue 4), so success is not asserted here.
  jq -n --argjson a "$first" --argjson b "$last" '$b - $a >= 0.01' | grep -q true || fail "reward rose by less than 0.01"
}
