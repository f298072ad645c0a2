#!/usr/bin/env bats
# rollout --history-every | selector-fit | moe-run | metrics on a small course with the shipped flat and stairs-up
# experts: metrics' selection figures are the step records counted; the oracle; one-line errors for bad inputs.

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies"
  export D="$BATS_FILE_TMPDIR"
  cd "$D"
  # 5 m tiles of both kinds; both experts act on both, 1 s windows every 0.25 s (5 s windows would need
  # longer episodes than these tiles give).
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 5 -o flat.mp
  terrain-gen --type stairs --direction up --rows 2 --cols 1 --first-level 6 --tile-size 5 -o stairs.mp
  for policy in flat stairs-up; do
    for kind in flat stairs; do
      rollout --policy "$P/$policy.policy" --terrain $kind.mp --episodes-per-tile 3 --episode-length 8 --seed 2 \
        --history 1 --history-every 0.25 --summary-only --threads 1 -o h-$policy-$kind.mp
    done
  done
  cat h-flat-flat.mp | selector-fit - h-flat-stairs.mp h-stairs-up-flat.mp h-stairs-up-stairs.mp --epochs 15 \
    --batch 16 --seed 3 -q -o terrain.selector > report.txt
  terrain-gen --course "flat@3,stairs-up:6@4,flat@2" -o course.mp
}

setup() {
  cd "$D"
}

@test "selector-fit: a selector of both kinds, both candidates reported, the same bytes for the same seed" {
  grep -q '^mlp' report.txt
  grep -q '^conv' report.txt
  grep -q '^flat ' report.txt
  grep -q '^stairs-up ' report.txt
  for run in a b; do
    selector-fit h-*.mp --epochs 15 --batch 16 --seed 3 -q -o again.selector --json > report.json
    mv again.selector $run.selector
  done
  cmp a.selector b.selector
  run jq -r '.classes | join(",")' report.json
  assert_output "flat,stairs-up"
  run jq -r '.candidates | map(.model) | join(",")' report.json
  assert_output "mlp,conv"
}

@test "rollout | selector-fit | moe-run | metrics: selection accuracy and switches are the step records counted" {
  moe-run --selector terrain.selector --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" \
    --terrain course.mp --episodes-per-tile 3 --episode-length 15 --select-every 0.1 --min-dwell 0.2 --seed 5 \
    --threads 2 --json > moe.jsonl
  # Every step names its expert and the true kind; the selector's probabilities once a whole window exists.
  run jq -s '[.[] | select(.kind == "step")] | all(has("expert") and has("terrain_kind"))' moe.jsonl
  assert_output true
  run jq -s '[.[] | select(.kind == "step" and .t > 1.2)] | all(.probs | length == 2)' moe.jsonl
  assert_output true
  run jq -s '[.[] | select(.kind == "step" and .t < 0.9)] | all(.expert == "flat" and (has("probs") | not))' moe.jsonl
  assert_output true
  moe-run --selector terrain.selector --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" \
    --terrain course.mp --episodes-per-tile 3 --episode-length 15 --select-every 0.1 --min-dwell 0.2 --seed 5 \
    --threads 2 -o moe.mp
  metrics selection moe.mp -f json > sel.jsonl
  want=$(jq -s '[.[] | select(.kind == "step")] | ([.[] | select(.expert == .terrain_kind)] | length) / length' moe.jsonl)
  got=$(jq '.selection_accuracy' sel.jsonl)
  awk -v a="$want" -v b="$got" 'BEGIN { exit !(a - b < 1e-9 && b - a < 1e-9) }' || fail "metrics says $got, the steps $want"
  # Switches: the episode records' counts, and the expert changes between consecutive steps.
  switches=$(jq -s '[.[] | select(.kind == "episode") | .switches] | add' moe.jsonl)
  episodes=$(jq -s '[.[] | select(.kind == "episode")] | length' moe.jsonl)
  [ "$episodes" -eq 3 ]
  changes=$(jq -rs '[.[] | select(.kind == "step")] | [range(1; length) as $i | select(.[$i].episode == .[$i - 1].episode and .[$i].expert != .[$i - 1].expert)] | length' moe.jsonl)
  [ "$changes" -eq "$switches" ] || fail "$changes expert changes in the steps, $switches in the episode records"
  run jq -r '"\(.switches_per_episode * .episodes | round)"' sel.jsonl
  assert_output "$switches"
  # The same bytes on one thread.
  moe-run --selector terrain.selector --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" \
    --terrain course.mp --episodes-per-tile 3 --episode-length 15 --select-every 0.1 --min-dwell 0.2 --seed 5 \
    --threads 1 --json > moe1.jsonl
  cmp moe.jsonl moe1.jsonl
  # Accuracy over time: the bins' steps add up to all the steps.
  metrics selection moe.mp --bin 1 -f json > bins.jsonl
  run jq -s 'map(.steps) | add' bins.jsonl
  assert_output "$(jq -s '[.[] | select(.kind == "step")] | length' moe.jsonl)"
}

@test "moe-run --oracle: the true kind's expert acts, but for the step that crosses onto a new kind" {
  moe-run --oracle --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" --terrain course.mp \
    --episodes-per-tile 2 --episode-length 15 --seed 5 --json > oracle.jsonl
  moe-run --oracle --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" --terrain course.mp \
    --episodes-per-tile 2 --episode-length 15 --seed 5 -o oracle.mp
  run jq -r '.controller' <(head -n 1 oracle.jsonl)
  assert_output oracle
  wrong=$(jq -s '[.[] | select(.kind == "step")] | [range(0; length) as $i | select(.[$i].expert != .[$i].terrain_kind and ($i == 0 or .[$i - 1].terrain_kind == .[$i].terrain_kind))] | length' oracle.jsonl)
  [ "$wrong" -eq 0 ] || fail "$wrong steps acted by another expert than the kind's, away from a crossing"
  metrics selection oracle.mp -f json > o.jsonl
  run jq '.selection_accuracy > 0.97' o.jsonl
  assert_output true
}

@test "moe-run and selector-fit: bad inputs exit 1 or 2 with one line" {
  # A selector class without an expert.
  expect_error 1 moe-run --selector terrain.selector --expert flat="$P/flat.policy" --terrain course.mp
  [[ "$stderr" == *"stairs-up"* ]] || fail "message does not name the class: $stderr"
  # An expert trained with other observations (joint velocities scaled 0.1, not 0.05).
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o f3.mp
  ppo-train -t f3.mp -o scaled.policy -n 1 --num-envs 4 --minibatches 2 --steps-per-env 8 --obs-scale-dof-vel 0.1 \
    --threads 1 -l scaled.log 2> /dev/null
  expect_error 1 moe-run --selector terrain.selector --expert flat="$P/flat.policy" --expert stairs-up=scaled.policy \
    --terrain course.mp
  [[ "$stderr" == *"scaled.policy"*"observations"* ]] || fail "message does not name the expert: $stderr"
  expect_error 1 moe-run --selector terrain.selector --expert flat=scaled.policy --expert stairs-up="$P/stairs-up.policy" \
    --terrain course.mp
  # Usage errors: no selector, a malformed or unknown kind, a default without an expert.
  expect_error 2 moe-run --expert flat="$P/flat.policy" --terrain course.mp
  expect_error 2 moe-run --selector terrain.selector --expert flat --terrain course.mp
  expect_error 2 moe-run --selector terrain.selector --expert stairs-sideways="$P/flat.policy" --terrain course.mp
  expect_error 2 moe-run --selector terrain.selector --expert stairs-up="$P/stairs-up.policy" --terrain course.mp
  expect_error 2 moe-run --oracle --expert flat="$P/flat.policy" --confidence 1.5 --terrain course.mp
  expect_error 1 moe-run --selector missing.selector --expert flat="$P/flat.policy" --terrain course.mp
  expect_error 1 moe-run --selector h-flat-flat.mp --expert flat="$P/flat.policy" --terrain course.mp
  # Histories of another observation size: a hand-made stream whose windows hold 40 values a row.
  python3 - <<'PY'
import struct
def pack(v):
    if isinstance(v, bool): return b'\xc3' if v else b'\xc2'
    if isinstance(v, int): return b'\xd3' + struct.pack('>q', v)
    if isinstance(v, float): return b'\xcb' + struct.pack('>d', v)
    if isinstance(v, str):
        b = v.encode(); return b'\xdb' + struct.pack('>I', len(b)) + b
    if isinstance(v, list): return b'\xdd' + struct.pack('>I', len(v)) + b''.join(pack(x) for x in v)
    if isinstance(v, dict):
        return b'\xdf' + struct.pack('>I', len(v)) + b''.join(pack(k) + pack(x) for k, x in v.items())
header = {"format": "wheely.rollout", "version": "1.2", "producer": "test", "args": {}, "control_dt": 0.02,
          "task": {}}
window = {"kind": "history", "episode": 0, "t": 1.0, "terrain": "flat", "direction": "none", "level": 1,
          "tile": 0, "uniform": True, "steps": 2, "obs_size": 40, "obs": [0.0] * 80}
open("h40.mp", "wb").write(pack(header) + pack(window))
PY
  expect_error 1 selector-fit h40.mp h-flat-flat.mp
  [[ "$stderr" == *"h40.mp"*"obs_size"*"52"* ]] || fail "message does not name the file and the size: $stderr"
  expect_error 2 selector-fit h-flat-flat.mp --model lstm
  expect_error 1 selector-fit h-flat-flat.mp
  [[ "$stderr" == *"one terrain kind"* ]] || fail "$stderr"
}
