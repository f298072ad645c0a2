#!/usr/bin/env bats
# rollout end to end: conventions, one-line errors for bad inputs, the stream's records, determinism over threads.

load test_helper

setup() {
  enter_run_dir
  # Two 3 m flat tiles: a 1 m spawn strip, 1 m of ground, a 1 m end strip.
  [ -f ../flat.mp ] || terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o ../flat.mp
}

# Run rollout with the given arguments: it must exit with status $1, print exactly one line on stderr naming
# the program, and leave no output file.
expect_error() {
  local want=$1
  shift
  run --separate-stderr rollout "$@" -o out.mp
  [ "$status" -eq "$want" ] || fail "rollout $*: exit $status, expected $want (stderr: $stderr)"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "rollout $*: expected one line on stderr, got: $stderr"
  [[ "$stderr" == rollout:* ]] || fail "rollout $*: message does not name the program: $stderr"
  [ ! -e out.mp ] || fail "rollout $*: left out.mp behind"
}

@test "rollout --help and --version exit 0" {
  run rollout --help
  assert_success
  assert_output --partial "--policy"
  assert_output --partial "--controller"
  assert_output --partial "--episodes-per-tile"
  assert_output --partial "--history-every"
  run rollout --version
  assert_success
  assert_line --index 0 --regexp '^rollout [0-9]+\.[0-9]+\.[0-9]+$'
}

@test "rollout: bad controllers, policies and selections exit 1 or 2 with one line" {
  expect_error 2 --terrain ../flat.mp
  expect_error 2 --controller wobble --terrain ../flat.mp
  expect_error 2 --controller bezier --policy x.policy --terrain ../flat.mp
  expect_error 2 --controller bezier --terrain ../flat.mp --levels 1,x
  expect_error 2 --controller bezier --terrain ../flat.mp --levels 5-2
  expect_error 2 --controller bezier --terrain ../flat.mp --levels 3
  expect_error 2 --controller bezier --terrain ../flat.mp --tiles 7
  expect_error 2 --controller bezier --terrain ../flat.mp --episodes-per-tile 0
  expect_error 2 --controller bezier --terrain ../flat.mp --step-height -1
  expect_error 1 --policy missing.policy --terrain ../flat.mp
  printf 'not a policy at all\n' > corrupt.policy
  expect_error 1 --policy corrupt.policy --terrain ../flat.mp
  # A policy-format file without its contents: the message names the missing field.
  python3 -c 'import sys; sys.stdout.buffer.write(bytes([0x84,0xa6])+b"format"+bytes([0xad])+b"wheely.policy"+bytes([0xa7])+b"version"+bytes([0xa3])+b"1.0"+bytes([0xa8])+b"producer"+bytes([0xa4])+b"test"+bytes([0xa4])+b"args"+bytes([0x80]))' > empty.policy
  expect_error 1 --policy empty.policy --terrain ../flat.mp
  [[ "$stderr" == *"robot"* ]] || fail "message does not name the missing field: $stderr"
  expect_error 1 --controller bezier --terrain missing.mp
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 | head -c 300 > cut.mp
  expect_error 1 --controller bezier --terrain cut.mp
}

@test "rollout: heightfield tiles too give the same episodes on 1 and 2 threads, run after run" {
  # Worlds built in both threads on one shared heightfield ground gave different episodes from run to run; each
  # thread now simulates its own copy. The shipped slope expert, 20 episodes on the ten slopes of Table II.
  terrain-gen --type slope --direction up --rows 10 --cols 1 --seed 2 -o slopes.mp
  policy="$BATS_TEST_DIRNAME/../../share/policies/slope-up.policy"
  for run in a b; do
    rollout --policy "$policy" --terrain slopes.mp --episodes-per-tile 2 --episode-length 20 --seed 3 --threads 2 \
      --summary-only --json | records > "t2$run.jsonl"
  done
  rollout --policy "$policy" --terrain slopes.mp --episodes-per-tile 2 --episode-length 20 --seed 3 --threads 1 \
    --summary-only --json | records > t1.jsonl
  [ "$(wc -l < t1.jsonl)" -eq 20 ]
  cmp t1.jsonl t2a.jsonl
  cmp t1.jsonl t2b.jsonl
}

@test "rollout --json: header, steps, histories and episode records" {
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 2 --episode-length 2 \
    --history 1 --history-every 0.5 --seed 4 --json > r.jsonl
  run python3 - r.jsonl <<'PY'
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
h = lines[0]
assert h["format"] == "wheely.rollout" and h["controller"] == "bezier" and h["seed"] == 4, h
assert len(h["joint_names"]) == 16 and h["terrain"]["mode"] == "grid" and h["episodes"] == 4, h
recs = lines[1:-1]
assert lines[-1] == {"end_of_stream": True, "records": len(recs)}, lines[-1]
eps = [r for r in recs if r["kind"] == "episode"]
steps = [r for r in recs if r["kind"] == "step"]
hist = [r for r in recs if r["kind"] == "history"]
assert [e["episode"] for e in eps] == [0, 1, 2, 3], eps
assert [e["tile"] for e in eps] == [0, 0, 1, 1]
assert len(steps) == 4 * 100 and len(hist) == 4 * 3, (len(steps), len(hist))
for e in eps:
    for k in ["success", "duration", "distance_covered", "final_distance", "mean_speed", "max_speed", "energy",
              "mean_torque", "fell", "timeout", "terrain", "direction", "level", "seed", "controller"]:
        assert k in e, k
    assert e["terrain"] == "flat" and e["direction"] == "none" and e["level"] == 1 and e["duration"] == 2
    assert e["timeout"] and not e["success"] and not e["fell"]
assert len(set(e["seed"] for e in eps)) == 4
for s in steps:
    assert len(s["joint_pos"]) == 16 and len(s["action"]) == 16 and len(s["base_quat"]) == 4
    assert s["terrain"] == "flat" and s["level"] == 1
for w in hist:
    assert w["steps"] == 50 and w["obs_size"] == 52 and len(w["obs"]) == 50 * 52 and w["uniform"]
# Records come in episode order: each episode's steps, then its summary.
order = [r["episode"] for r in recs]
assert order == sorted(order)
print("ok")
PY
  assert_success
  assert_output "ok"
}

@test "rollout: the same seed gives the same bytes for any thread count; --summary-only keeps the summaries" {
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --threads 1 > t1.mp
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --threads 2 > t2.mp
  [ -s t1.mp ]
  cmp t1.mp t2.mp
  # The terrain from stdin: the same records (only the header's args say where it came from).
  rollout --controller bezier --episodes-per-tile 3 --episode-length 1.5 --json < ../flat.mp | tail -n +2 > stdin.jsonl
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --json | tail -n +2 > file.jsonl
  [ -s stdin.jsonl ]
  cmp stdin.jsonl file.jsonl
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --seed 2 > s2.mp
  run cmp -s t1.mp s2.mp
  assert_failure
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --summary-only --json |
    jq -c 'select(.kind == "episode")' > summary.jsonl
  rollout --controller bezier --terrain ../flat.mp --episodes-per-tile 3 --episode-length 1.5 --json |
    jq -c 'select(.kind == "episode")' > full.jsonl
  [ "$(wc -l < summary.jsonl)" -eq 6 ]
  cmp summary.jsonl full.jsonl
}

@test "rollout --shard I/N: the shards' records, sorted by episode, are one process's, and metrics reads them as one" {
  policy="$BATS_TEST_DIRNAME/../../share/policies/flat.policy"
  common=(--policy "$policy" --terrain ../flat.mp --episodes-per-tile 3 --episode-length 4 --seed 5 --threads 1)
  rollout "${common[@]}" --json -o all.jsonl
  rollout "${common[@]}" --shard 0/2 --json -o s0.jsonl
  rollout "${common[@]}" --shard 1/2 --json -o s1.jsonl
  [ "$(tail -n +2 s0.jsonl | jq -c 'select(.kind == "episode") | .episode' | paste -sd,)" = "0,2,4" ]
  diff <(records all.jsonl | jq -sc 'sort_by(.episode)') <(records s0.jsonl s1.jsonl | jq -sc 'sort_by(.episode)')
  [ "$(head -n 1 s1.jsonl | jq -c '[.shard, .shards, .episodes]')" = "[1,2,3]" ]
  rollout "${common[@]}" -o all.mp
  rollout "${common[@]}" --shard 0/2 -o s0.mp
  rollout "${common[@]}" --shard 1/2 -o s1.mp
  diff <(metrics success all.mp) <(metrics success s0.mp s1.mp)
  diff <(metrics episodes all.mp) <(metrics episodes s0.mp s1.mp)
  expect_error 2 "${common[@]}" --shard 2/2
  expect_error 2 "${common[@]}" --shard 1/x
  expect_error 2 "${common[@]}" --shard 7/9
}

@test "rollout --physics-dt: the header records the step and the decimation that keep the control period" {
  policy="$BATS_TEST_DIRNAME/../../share/policies/flat.policy"
  common=(--policy "$policy" --terrain ../flat.mp --episodes-per-tile 1 --episode-length 2 --seed 3 --threads 1 --json)
  rollout "${common[@]}" -o own.jsonl
  rollout "${common[@]}" --physics-dt 0.01 -o coarse.jsonl
  [ "$(head -n 1 own.jsonl | jq -c '[.sim.dt, .sim.decimation, .control_dt]')" = "[0.005,4,0.02]" ]
  [ "$(head -n 1 coarse.jsonl | jq -c '[.sim.dt, .sim.decimation, .control_dt]')" = "[0.01,2,0.02]" ]
  # Control steps stay 0.02 s apart (an episode's steps times 0.02 is its duration); other physics: other episodes.
  steps=$(jq -c 'select(.kind == "step")' coarse.jsonl | wc -l)
  [ "$steps" -gt 0 ]
  [ "$(jq -s '[.[] | select(.kind == "episode") | .duration] | add / 0.02 | round' coarse.jsonl)" -eq "$steps" ]
  run cmp -s <(tail -n +2 own.jsonl) <(tail -n +2 coarse.jsonl)
  assert_failure
  expect_error 2 "${common[@]}" --physics-dt 0.003
  expect_error 2 "${common[@]}" --physics-dt 0.05
  expect_error 2 "${common[@]}" --physics-dt -1
}

@test "rollout --friction-range, --added-mass-range: the task's own ranges give its bytes; others, their draws" {
  # Stating the policy's own ranges (its header's task) changes nothing but the header's arguments; narrower
  # ones put every episode's draw inside them and change the episodes.
  policy="$BATS_TEST_DIRNAME/../../share/policies/flat.policy"
  common=(--policy "$policy" --terrain ../flat.mp --episodes-per-tile 3 --episode-length 2 --seed 4 --threads 1 --json)
  rollout "${common[@]}" --domain-randomization -o own.jsonl
  friction=$(head -n 1 own.jsonl | jq -r '.task | "\(."friction-min"),\(."friction-max")"')
  mass=$(head -n 1 own.jsonl | jq -r '.task | "\(."added-mass-min"),\(."added-mass-max")"')
  [ "$(head -n 1 own.jsonl | jq -c '.task | [."randomize-friction", ."randomize-base-mass"]')" = "[true,true]" ]
  rollout "${common[@]}" --domain-randomization --friction-range "$friction" --added-mass-range "$mass" -o stated.jsonl
  cmp <(tail -n +2 own.jsonl) <(tail -n +2 stated.jsonl)
  [ "$(jq -c 'select(.kind == "episode") | .friction' own.jsonl | sort -u | wc -l)" -eq 6 ]
  rollout "${common[@]}" --friction-range 0.3,0.4 --added-mass-range 1,1 -o narrow.jsonl
  [ "$(head -n 1 narrow.jsonl | jq -c '.task | [."randomize-friction", ."friction-min", ."friction-max", ."added-mass-min", ."obs-noise"]')" = "[true,0.3,0.4,1,false]" ]
  [ "$(jq -c 'select(.kind == "episode") | (.friction >= 0.3 and .friction <= 0.4 and .added_mass == 1)' narrow.jsonl | sort -u)" = "true" ]
  run cmp -s <(tail -n +2 own.jsonl) <(tail -n +2 narrow.jsonl)
  assert_failure
  expect_error 2 "${common[@]}" --friction-range 0.5
  expect_error 2 "${common[@]}" --friction-range 1,0.5
  expect_error 2 "${common[@]}" --added-mass-range -1,2
}
