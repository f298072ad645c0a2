#!/usr/bin/env bats
# A controller outside the simulator: rollout and moe-run --obs-in, stepped in lockstep by wheely-sim --mode pipe in
# another process through FIFOs, give their own in-process episode (the same seed, spawn and terrain) to 1e-6 on the
# actions and the base position, for an expert, the student, the gate and the selector's mixture; the observation
# form; the episode-start marker; one-line errors for bad records, closed pipes and disagreeing settings, never a
# hang (every program under timeout).

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies"
  export D="$BATS_FILE_TMPDIR"
  cd "$D"
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 20 -o flat.mp   # 7 s of the flat expert
  terrain-gen --course "flat@3,stairs-up:2@3,flat@2" -o course.mp
  # Long enough for the selector's 5 s window and its switches before the goal.
  terrain-gen --course "flat@12,slope-up:3@6,flat@2" -o long-course.mp
  # shellcheck source=../../scripts/kinds.sh
  . "$BATS_TEST_DIRNAME/../../scripts/kinds.sh"
  EXPERTS=()
  for k in "${KINDS7[@]}"; do EXPERTS+=(--expert "$k=$P/$k.policy"); done
  export MIXTURE="--selector $P/terrain.selector ${EXPERTS[*]}"
}

setup() {
  mkdir -p "$BATS_TEST_TMPDIR/run"
  cd "$BATS_TEST_TMPDIR/run"
}

# Runs the controller command ($@, without --obs-in) on TERRAIN in process for SECONDS (inproc.jsonl), then outside
# the simulator: wheely-sim --mode pipe from the same episode's seed on the same terrain writes its states into the
# FIFO states.fifo, the controller reads them there and writes its actions into the FIFO actions.fifo, which
# wheely-sim reads (states.jsonl keeps wheely-sim's states); FORM is msgpack or json for both streams.
close_loop() {
  local terrain=$1 seconds=$2 form=$3
  shift 3
  timeout 120 "$@" --terrain "$D/$terrain" --episode-length "$seconds" --seed 3 --json -o inproc.jsonl
  local seed json=()
  seed=$(jq -r 'select(.kind == "episode") | .seed' inproc.jsonl)
  [ "$form" = json ] && json=(--json)
  mkfifo states.fifo actions.fifo
  timeout 120 "$@" --obs-in states.fifo -o actions.fifo "${json[@]}" 2> controller.err &
  local controller=$!
  # wheely-sim opens its actions (the controller's output) before its states, as the controller does.
  timeout 120 wheely-sim --mode pipe --terrain "$D/$terrain" --spawn random --seed "$seed" --wheel-action-scale 5 \
    --duration "$seconds" "${json[@]}" < actions.fifo | tee states.out > states.fifo
  local sim_status=${PIPESTATUS[0]}
  wait "$controller" || fail "the controller exited $?: $(cat controller.err)"
  [ "$sim_status" -eq 0 ] || fail "wheely-sim exited $sim_status"
  if [ "$form" = json ]; then cp states.out states.jsonl; else
    /usr/bin/python3 -c '
import json, msgpack, sys
for r in msgpack.Unpacker(open("states.out", "rb"), raw=False): print(json.dumps(r))' > states.jsonl
  fi
}

# The in-process episode's step records against wheely-sim's states that carry an action, step by step: the actions
# and the base positions within 1e-6, over at least $1 steps.
same_trajectory() {
  /usr/bin/python3 - "$1" <<'PY'
import json, sys
inproc = [r for r in map(json.loads, open("inproc.jsonl")) if r.get("kind") == "step"]
sim = [r for r in map(json.loads, open("states.jsonl")) if "action" in r]
n = len(inproc)
assert n >= int(sys.argv[1]), f"the in-process episode has only {n} steps"
assert len(sim) >= n, f"wheely-sim wrote {len(sim)} states, the episode {n} steps"
worst_a = worst_p = 0.0
for a, b in zip(inproc, sim):
    assert a["step"] == b["step"], (a["step"], b["step"])
    worst_a = max(worst_a, max(abs(x - y) for x, y in zip(a["action"], b["action"])))
    worst_p = max(worst_p, max(abs(x - y) for x, y in zip(a["base_pos"], b["base_pos"])))
    assert worst_a <= 1e-6 and worst_p <= 1e-6, f"step {a['step']}: actions {worst_a}, base position {worst_p}"
print(f"{n} steps: actions within {worst_a:g}, base position within {worst_p:g}")
PY
}

@test "rollout --obs-in: an expert stepped by wheely-sim through FIFOs is its own in-process episode (msgpack)" {
  close_loop flat.mp 8 msgpack rollout --policy "$P/flat.policy"
  run same_trajectory 300
  assert_success
}

@test "rollout --obs-in: the student keeps its history as in process (JSON Lines, a course)" {
  close_loop course.mp 8 json rollout --policy "$P/student.policy"
  run same_trajectory 300
  assert_success
}

@test "moe-run --gate --obs-in: the gate keeps its history as in process" {
  close_loop course.mp 8 json moe-run --gate "$P/gate.gate"
  run same_trajectory 300
  assert_success
}

@test "moe-run --obs-in: the selector's mixture keeps its window, dwell and blend as in process" {
  # shellcheck disable=SC2086
  close_loop long-course.mp 10 msgpack moe-run $MIXTURE --blend 0.1
  run same_trajectory 400
  assert_success
  # The selector answered (5 s windows) and the mixture switched experts on the way, blending, in both runs alike.
  run jq -r 'select(.kind == "episode") | .switches' inproc.jsonl
  [ "$output" -ge 2 ] || fail "the mixture switched $output times"
  grep -q blend_weight inproc.jsonl
}

@test "--obs-in from a pipe, actions to stdout: the closed loop of the man page, one FIFO" {
  timeout 60 rollout --policy "$P/flat.policy" --terrain "$D/flat.mp" --episode-length 2 --seed 3 --json -o inproc.jsonl
  seed=$(jq -r 'select(.kind == "episode") | .seed' inproc.jsonl)
  mkfifo actions.fifo
  run bash -o pipefail -c "timeout 60 wheely-sim --mode pipe --terrain '$D/flat.mp' --spawn random --seed $seed \
    --wheel-action-scale 5 --duration 2 --json < actions.fifo | tee states.jsonl |
    timeout 60 rollout --policy '$P/flat.policy' --obs-in - > actions.fifo"
  assert_success
  run same_trajectory 100
  assert_success
}

@test "--obs-in: records of the observation itself give the in-process actions" {
  # rollout's one-step history windows hold the observation the student acted on at every step.
  timeout 60 rollout --policy "$P/student.policy" --terrain "$D/course.mp" --episode-length 4 --seed 3 \
    --history 0.02 --history-every 0.02 --json -o inproc.jsonl
  { echo '{"format": "wheely.observations", "version": "1.0"}'
    jq -c 'select(.kind == "history") | {obs}' inproc.jsonl; } > obs.jsonl
  timeout 60 rollout --policy "$P/student.policy" --obs-in obs.jsonl --json -o actions.jsonl
  run /usr/bin/python3 - <<'PY'
import json
steps = [r["action"] for r in map(json.loads, open("inproc.jsonl")) if r.get("kind") == "step"]
lines = [json.loads(l) for l in open("actions.jsonl")]
# The header says what a robot's driver needs to turn the actions into joint targets.
h = lines[0]
assert h["format"] == "wheely.actions" and h["control_dt"] == 0.02, h
assert len(h["joint_names"]) == len(h["default_joint_pos"]) == 16 and h["control"]["wheel_action_scale"] == 5, h
acts = [r["action"] for r in lines[1:-1]]
assert lines[-1] == {"end_of_stream": True, "records": len(acts)}, lines[-1]
assert len(acts) == len(steps) >= 150, (len(acts), len(steps))
assert acts == steps, next(i for i, (a, b) in enumerate(zip(acts, steps)) if a != b)
PY
  assert_success
}

@test "--obs-in: an episode-start marker resets the controller's state; without one it runs on" {
  close_loop course.mp 2 json moe-run --gate "$P/gate.gate"
  # The first 60 states twice, the second time from step 0 again (a new episode), or renumbered on (the same one);
  # each stream ends with its end record.
  end='{"end_of_stream": true, "records": 120}'
  { head -n 61 states.jsonl; sed -n 2,61p states.jsonl; echo "$end"; } > again.jsonl
  { head -n 61 states.jsonl; sed -n 2,61p states.jsonl | jq -c '.step += 60'; echo "$end"; } > on.jsonl
  for f in again on; do
    timeout 60 moe-run --gate "$P/gate.gate" --obs-in $f.jsonl --json -o $f-actions.jsonl
    [ "$(records $f-actions.jsonl | wc -l)" -eq 120 ] || fail "$f: $(records $f-actions.jsonl | wc -l) actions"
  done
  cmp <(sed -n 2,61p again-actions.jsonl) <(sed -n 62,121p again-actions.jsonl)
  cmp -s <(sed -n 2,61p on-actions.jsonl) <(sed -n 62,121p on-actions.jsonl) && fail "the two episodes acted alike"
  # A reset record starts an episode as step 0 does.
  { head -n 61 states.jsonl; sed -n 2,61p states.jsonl | jq -c 'del(.step) | if .t == 0 then .reset = true else . end'
    echo "$end"; } > reset.jsonl
  timeout 60 moe-run --gate "$P/gate.gate" --obs-in reset.jsonl --json -o reset-actions.jsonl
  cmp again-actions.jsonl reset-actions.jsonl
}

@test "--obs-in: a bad record is an error naming the record and field, exit 1" {
  header='{"format": "wheely.observations", "version": "1.0"}'
  check() {
    run --separate-stderr timeout 20 rollout --policy "$P/flat.policy" --obs-in - --json <<< "$1"
    [ "$status" -eq 1 ] || fail "exit $status for $1: $stderr"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "expected one line: $stderr"
    [[ "$stderr" == "rollout: <stdin>: "*"$2"* ]] || fail "for $1: $stderr"
  }
  check "$header"$'\n''{"obs": [1, 2, 3]}' "line 2: field 'obs': expected an array of 52 numbers, got 3"
  check "$header"$'\n''{"imu_ang_vel": [0, 0, 0]}' "field 'projected_gravity': expected to be present"
  # wheely-sim's states on the plane have no goal: the commands must come with the sensors.
  wheely-sim --duration 0.02 --json | sed 1d > plane.jsonl
  check "$header"$'\n'"$(head -n 1 plane.jsonl)" "field 'goal_distance': expected to be present beside the sensors"
  check '{"format": "wheely.actions", "version": "1.0"}' \
    "line 1: format is 'wheely.actions', expected 'wheely.observations' or 'wheely.trajectory'"
}

@test "--obs-in: a stream cut inside a record, and a reader that closes the action stream, exit 1" {
  wheely-sim --terrain "$D/flat.mp" --wheel-action-scale 5 --duration 0.1 -o states.mp
  # Cut inside the last state, before the end record (a few dozen bytes).
  size=$(stat -c %s states.mp)
  run --separate-stderr bash -c "head -c $((size - 60)) states.mp | timeout 20 rollout --policy '$P/flat.policy' --obs-in - > /dev/null"
  [ "$status" -eq 1 ] && [[ "$stderr" == "rollout: <stdin>: byte "*": truncated"* ]] || fail "exit $status: $stderr"
  # The reader of the actions (head) leaves at once; the states come later, and more of them than were answered:
  # exit 1, neither a hang nor a silent SIGPIPE.
  run --separate-stderr bash -c "{ sleep 0.5; cat states.mp; sleep 3; } |
    timeout 20 rollout --policy '$P/flat.policy' --obs-in - | head -c 1 > /dev/null; exit \${PIPESTATUS[1]}"
  [ "$status" -eq 1 ] && [[ "$stderr" == "rollout: <stdout>: the reader closed the action stream while <stdin> goes on"* ]] ||
    fail "exit $status: $stderr"
  # A driver that leaves after its last state, closing both ends, ends the run: exit 0.
  wheely-sim --terrain "$D/flat.mp" --wheel-action-scale 5 --duration 0 -o one.mp
  run --separate-stderr bash -c "{ sleep 0.5; cat one.mp; sleep 0.3; } |
    timeout 20 rollout --policy '$P/flat.policy' --obs-in - | head -c 1 > /dev/null; exit \${PIPESTATUS[1]}"
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
}

@test "--obs-in: a simulator that runs other settings than the controller's is refused, and the loop ends" {
  mkfifo actions.fifo
  run --separate-stderr bash -c "timeout 60 wheely-sim --mode pipe --terrain '$D/flat.mp' --duration 1 < actions.fifo |
    timeout 60 rollout --policy '$P/flat.policy' --obs-in - > actions.fifo; exit \${PIPESTATUS[1]}"
  [ "$status" -eq 1 ] || fail "exit $status: $stderr"
  [[ "$stderr" == *"rollout: <stdin>: header: 'control.wheel_action_scale' is 0.25, the controller's 5"*"(wheely-sim --wheel-action-scale 5)"* ]] ||
    fail "$stderr"
}

@test "--obs-in: the episode options, the perturbations and the oracle are usage errors (exit 2)" {
  for extra in "--terrain $D/flat.mp" "--seed 2" "--episode-length 3" "--summary-only"; do
    # shellcheck disable=SC2086
    run --separate-stderr timeout 20 rollout --policy "$P/flat.policy" --obs-in - $extra < /dev/null
    [ "$status" -eq 2 ] && [[ "$stderr" == "rollout: ${extra%% *} sets up the simulated episodes; with --obs-in"* ]] ||
      fail "$extra: exit $status: $stderr"
  done
  for extra in "--latency-max 0.02" "--obs-noise true"; do
    # shellcheck disable=SC2086
    run --separate-stderr timeout 20 moe-run --gate "$P/gate.gate" --obs-in - $extra < /dev/null
    [ "$status" -eq 2 ] && [[ "$stderr" == "moe-run: ${extra%% *} perturbs the simulated robot; with --obs-in"* ]] ||
      fail "$extra: exit $status: $stderr"
  done
  run --separate-stderr timeout 20 moe-run --oracle --expert flat="$P/flat.policy" --obs-in - < /dev/null
  [ "$status" -eq 2 ] && [[ "$stderr" == "moe-run: --oracle switches on the true kind under the robot"* ]] ||
    fail "exit $status: $stderr"
}
