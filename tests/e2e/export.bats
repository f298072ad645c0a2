#!/usr/bin/env bats
# The shipped controllers exported for a robot (rollout --export, moe-run --export): each ONNX file passes onnx's
# checker and, run step by step by OpenCV's importer, gives the actions (a gate's weights, a selector's
# probabilities) its controller recorded on the same observations; each C file compiles as C99 with every warning
# an error and gives them too (tests/e2e/check_export.py, 1e-5). Bad input: one line, nothing written.
# OpenCV runs the models because Debian 12's python3-onnx (1.12) predates onnx.reference, its reference evaluator.

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies" D="$BATS_FILE_TMPDIR"
  export CHECK="/usr/bin/python3 $BATS_TEST_DIRNAME/check_export.py"
  cd "$D"
  terrain-gen --course "flat@2,stairs-up:3@3,slope-down:4@3" -o course.mp
  # The simulator's default pose and joint controls, for the joint targets.
  wheely-sim --mode hold --duration 0.02 --json | head -n 1 > sim-header.json
  # Two episodes, each control step's observation as a one-row history window before its step record.
  local rec=(--episodes-per-tile 2 --history 0.02 --history-every 0.02 --threads 1)
  rollout --policy "$P/flat.policy" --terrain course.mp "${rec[@]}" --episode-length 3 -o flat-rec.mp
  rollout --policy "$P/student.policy" --terrain course.mp "${rec[@]}" --episode-length 3 -o student-rec.mp
  moe-run --gate "$P/gate.gate" --terrain course.mp "${rec[@]}" --episode-length 3 -o gate-rec.mp
  local experts=()
  for k in flat stairs-up stairs-down slope-up slope-down rough-up rough-down; do experts+=(--expert "$k=$P/$k.policy"); done
  # Past the selector's 5 s window, so that it selects, on a course too long to finish in that time.
  terrain-gen --course "flat@8,slope-up:2@8,flat@8" -o long.mp
  moe-run --selector "$P/terrain.selector" "${experts[@]}" --terrain long.mp "${rec[@]}" --episode-length 6 \
    -o selector-rec.mp
}

setup() {
  cd "$D"
}

@test "rollout --export FILE.onnx: a policy's model passes onnx's checker and OpenCV runs it to the policy's actions" {
  rollout --policy "$P/flat.policy" --export flat.onnx
  run $CHECK onnx policy flat.onnx flat-rec.mp --source "$P/flat.policy" --sim-header sim-header.json
  assert_success
  assert_output --partial "action: 300 compared"
  assert_output --partial "joint_target: 300 compared"
}

@test "rollout --export FILE.c: a policy as one C99 file, compiled with -Werror, gives the policy's actions" {
  rollout --policy "$P/flat.policy" --export flat.c
  grep -E '#include <(stdio|stdlib|string)\.h>' flat.c && fail "flat.c includes the C library"
  grep -q '^void flat_step(const float\* obs, float\* action) {' flat.c
  run $CHECK c policy flat.c flat-rec.mp --source "$P/flat.policy" --sim-header sim-header.json
  assert_success
  assert_output --partial "action: 300 compared"
}

@test "rollout --export: the student reads the history the caller keeps, in ONNX and in C" {
  rollout --policy "$P/student.policy" --export student.onnx
  rollout --policy "$P/student.policy" --export student.c
  run $CHECK onnx student student.onnx student-rec.mp --source "$P/student.policy" --sim-header sim-header.json
  assert_success
  assert_output --partial "next_history: 300 compared"
  assert_output --partial "action: 300 compared"
  run $CHECK c student student.c student-rec.mp --source "$P/student.policy" --sim-header sim-header.json
  assert_success
  assert_output --partial "action: 300 compared"
}

@test "moe-run --export: the gate, its seven experts embedded, gives the gate's actions and weights" {
  moe-run --gate "$P/gate.gate" --export gate.onnx
  moe-run --gate "$P/gate.gate" --export gate.c
  run $CHECK onnx gate gate.onnx gate-rec.mp --source "$P/gate.gate" --sim-header sim-header.json
  assert_success
  assert_output --partial "weights: 300 compared"
  run $CHECK c gate gate.c gate-rec.mp --source "$P/gate.gate" --sim-header sim-header.json
  assert_success
  assert_output --partial "weights: 300 compared"
  assert_output --partial "action: 300 compared"
}

@test "moe-run --selector S --export: the selector's probabilities at each of the mixture's selections" {
  moe-run --selector "$P/terrain.selector" --export terrain.onnx
  moe-run --selector "$P/terrain.selector" --export terrain.c
  # 300 steps an episode, a selection every 0.1 s from the 250th: 11 an episode.
  run $CHECK onnx selector terrain.onnx selector-rec.mp
  assert_success
  assert_output --partial "probs: 22 compared"
  run $CHECK c selector terrain.c selector-rec.mp
  assert_success
  assert_output --partial "probs: 22 compared"
}

@test "an export is the same bytes every time, and a rollout stream's header leaves --export out" {
  rollout --policy "$P/student.policy" --export a.onnx
  rollout --policy "$P/student.policy" --export b.onnx
  cmp a.onnx b.onnx
  mkdir -p a b
  moe-run --gate "$P/gate.gate" --export a/gate.c
  moe-run --gate "$P/gate.gate" --export b/gate.c
  cmp a/gate.c b/gate.c
  rollout --policy "$P/flat.policy" --terrain course.mp --summary-only --episode-length 0.1 --json -o s.jsonl
  run jq -r 'select(.format) | .args | has("export")' s.jsonl
  assert_output false
}

@test "--export: an unknown extension, an unwritable path, a kind not exportable: one line, exit 2 or 1, no file" {
  # export_error STATUS WANTED PROGRAM ARGS...: exit STATUS, one line naming the program and holding WANTED.
  export_error() {
    local want=$1 words=$2 program=$3
    shift 3
    run --separate-stderr "$program" "$@"
    [ "$status" -eq "$want" ] || fail "$program $*: exit $status, expected $want (stderr: $stderr)"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$program $*: expected one line on stderr, got: $stderr"
    [[ "$stderr" == "$program: "*"$words"* ]] || fail "$program $*: expected '$words' in: $stderr"
  }
  export_error 2 "--export 'flat.txt': expected FILE.onnx (an ONNX model) or FILE.c" \
    rollout --policy "$P/flat.policy" --export flat.txt
  export_error 1 "no/such/dir/flat.onnx" rollout --policy "$P/flat.policy" --export no/such/dir/flat.onnx
  export_error 2 "the built-in controllers are not exportable" rollout --controller bezier --export bezier.onnx
  export_error 2 "drop -o and --json" rollout --policy "$P/flat.policy" --export f.onnx -o out.mp
  export_error 2 "top-k is not exportable" moe-run --gate "$P/gate.gate" --top-k 2 --export g.onnx
  export_error 2 "the mixture's switching between experts is not exportable" \
    moe-run --selector "$P/terrain.selector" --expert flat="$P/flat.policy" --export m.onnx
  export_error 2 "not exportable" moe-run --oracle --expert flat="$P/flat.policy" --export m.c
  export_error 2 "expected --gate FILE or --selector FILE" moe-run --export m.c
  printf 'not a policy' > bad.policy
  export_error 1 "bad.policy" rollout --policy bad.policy --export bad.onnx
  for f in flat.txt no bezier.onnx f.onnx out.mp g.onnx m.onnx m.c bad.onnx; do
    [ ! -e "$f" ] || fail "$f was written"
  done
}
