#!/usr/bin/env bats
# One student from the experts: ppo-train --distill-expert distils the shipped flat and stairs-up experts into a
# student with a history encoder on a tiny course grid; rollout runs it like any policy; PPO fine-tunes it after a
# critic warm-up that leaves the actor as distilled; resumed runs equal uninterrupted ones; one-line errors.

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies"
  export D="$BATS_FILE_TMPDIR"
  cd "$D"
  terrain-gen --random-courses --kinds flat,stairs-up --rows 2 --cols 3 --segments 3 --segment-length 2,3 --seed 4 \
    -o courses.mp
  ppo-train -t courses.mp --distill-expert flat="$P/flat.policy" --distill-expert stairs-up="$P/stairs-up.policy" \
    --wheel-action-scale 5 --student-frames 4 --student-stride 3 --hidden 32,16 --init-std 0.1 --num-envs 16 \
    --steps-per-env 16 -n 12 --seed 2 --threads 1 -o student.policy -l distill.log 2> distill.err
}

setup() {
  cd "$D"
}

@test "distillation: the student imitates the experts far better than at its start" {
  run metrics curve distill.log --fields distill_loss -f csv
  [ "$status" -eq 0 ]
  first=$(awk -F, 'NR == 2 { print $3 }' <<< "$output")
  last=$(awk -F, 'END { print $3 }' <<< "$output")
  # The mean squared error of the action means on the student's own steps, labelled by the expert of the kind
  # under each robot: at least 5 times smaller after 12 iterations (0.46 to 0.013 when this was written).
  awk -v f="$first" -v l="$last" 'BEGIN { exit !(f > 0 && l < f / 5) }' || fail "distill_loss $first -> $last"
  # No PPO terms in a distillation log: nothing of them was computed.
  /usr/bin/python3 -c "
import msgpack
recs = [r for r in msgpack.Unpacker(open('distill.log', 'rb'), raw=False) if 'iteration' in r]
assert len(recs) == 12 and not any('surrogate_loss' in r or 'kl' in r for r in recs)
"
}

@test "the student's file holds its history, its convolution and its teachers; rollout runs it" {
  /usr/bin/python3 - <<'PY'
import msgpack
p = msgpack.unpackb(open("student.policy", "rb").read(), raw=False)
assert p["format"] == "wheely.policy", p["format"]
assert p["history"] == {"frames": 4, "stride": 3}, p["history"]
e = p["encoder"]
assert (e["channels"], e["steps"], e["out_channels"], e["kernel"], e["stride"]) == (52, 5, 16, 3, 2), e
assert len(e["params"]) == 16 * 3 * 52 + 16
# The head reads the current observation and the convolution's 16 x 2 features.
assert p["actor"]["inputs"] == 52 + 32 and p["actor"]["outputs"] == 16, p["actor"]
assert [t.split("=")[0] for t in p["training"]["distilled_from"]] == ["flat", "stairs-up"]
PY
  rollout --policy student.policy --terrain courses.mp --tiles 0,4 --episodes-per-tile 1 --episode-length 10 --seed 3 \
    --threads 1 -o run.mp
  run metrics success run.mp -f csv
  [ "$status" -eq 0 ]
  [[ "${lines[1]}" == student,course,* ]]
  # Deterministic: the same episodes again give the same bytes.
  rollout --policy student.policy --terrain courses.mp --tiles 0,4 --episodes-per-tile 1 --episode-length 10 --seed 3 \
    --threads 1 -o again.mp
  cmp run.mp again.mp
}

@test "PPO from the student: the critic warm-up leaves the actor as distilled, then the actor learns" {
  args=(-t courses.mp --init-policy student.policy --critic-warmup 2 --wheel-action-scale 5 --hidden 32,16
        --num-envs 16 --steps-per-env 16 --seed 3 --threads 1)
  ppo-train "${args[@]}" -n 2 -o warm.policy -l warm.log 2> /dev/null
  ppo-train "${args[@]}" -n 4 -o tuned.policy 2> /dev/null
  /usr/bin/python3 - <<'PY'
import msgpack
s, w, t = (msgpack.unpackb(open(f, "rb").read(), raw=False) for f in ("student.policy", "warm.policy", "tuned.policy"))
for k in ("history", "encoder", "actor", "normalizer", "action_std"):
    assert w[k] == s[k], k + " changed during the warm-up"
assert t["encoder"]["params"] != s["encoder"]["params"] and t["actor"]["params"] != s["actor"]["params"]
assert t["history"] == s["history"]
PY
  run metrics curve warm.log --fields value_loss -f csv
  [ "$status" -eq 0 ]
}

@test "PPO with the teacher's term: the log holds both losses, and the term holds the student near its teacher" {
  args=(-t courses.mp --init-policy student.policy --distill-expert flat="$P/flat.policy"
        --distill-expert stairs-up="$P/stairs-up.policy" --critic-warmup 1 --wheel-action-scale 5 --hidden 32,16
        --num-envs 16 --steps-per-env 16 --seed 3 --threads 1 -n 6 --learning-rate 1e-2 --lr-max 1e-2)
  ppo-train "${args[@]}" --distill-coef 50 -o held.policy -l held.log 2> /dev/null
  ppo-train "${args[@]}" --distill-coef 0.001 -o free.policy -l free.log 2> /dev/null
  /usr/bin/python3 - <<'PY'
import msgpack
def records(f):
    return [r for r in msgpack.Unpacker(open(f, "rb"), raw=False) if "iteration" in r]
held, free = records("held.log"), records("free.log")
for r in held + free:
    assert "distill_loss" in r and "kl" in r and "surrogate_loss" in r, sorted(r)
# The same first iteration (the critic's alone); after it, the strong term keeps the imitation error lower.
assert held[0]["distill_loss"] == free[0]["distill_loss"]
last = lambda rs: sum(r["distill_loss"] for r in rs[-3:]) / 3
assert last(held) < last(free), (last(held), last(free))
p = msgpack.unpackb(open("held.policy", "rb").read(), raw=False)
assert [t.split("=")[0] for t in p["training"]["distilled_from"]] == ["flat", "stairs-up"]
PY
}

@test "a distillation run resumed from its checkpoint writes the bytes of the run it continues" {
  for teacher in experts gate; do
    if [ $teacher = experts ]; then t=(--distill-expert flat="$P/flat.policy" --distill-expert stairs-up="$P/stairs-up.policy")
    else t=(--distill-gate "$P/gate.gate"); fi
    args=(-t courses.mp "${t[@]}" --wheel-action-scale 5 --student-frames 2 --student-stride 2 --encoder-kernel 2
          --encoder-stride 1 --hidden 16 --num-envs 8 --steps-per-env 8 --seed 5 --threads 1 --checkpoint-every 2)
    ppo-train "${args[@]}" -n 4 -o whole.policy 2> /dev/null
    ppo-train "${args[@]}" -n 2 --checkpoint ck -o half.policy 2> /dev/null
    ppo-train "${args[@]}" -n 4 --checkpoint ck --resume ck -o resumed.policy 2> /dev/null
    rm ck
    /usr/bin/python3 - <<'PY'
import msgpack
a, b = (msgpack.unpackb(open(f, "rb").read(), raw=False) for f in ("whole.policy", "resumed.policy"))
assert a.pop("args") != b.pop("args")
assert a == b, [k for k in a if a[k] != b.get(k)]
PY
  done
}

@test "distillation from a gate: the student learns the gate's mix of its experts" {
  ppo-train -t courses.mp --distill-gate "$P/gate.gate" --wheel-action-scale 5 --student-frames 4 --student-stride 3 \
    --hidden 32,16 --init-std 0.1 --num-envs 16 --steps-per-env 16 -n 12 --seed 2 --threads 1 -o from-gate.policy \
    -l from-gate.log 2> /dev/null
  run metrics curve from-gate.log --fields distill_loss -f csv
  first=$(awk -F, 'NR == 2 { print $3 }' <<< "$output")
  last=$(awk -F, 'END { print $3 }' <<< "$output")
  # 0.78 to 0.048 when this was written.
  awk -v f="$first" -v l="$last" 'BEGIN { exit !(f > 0 && l < f / 5) }' || fail "distill_loss $first -> $last"
  /usr/bin/python3 -c "
import msgpack
p = msgpack.unpackb(open('from-gate.policy', 'rb').read(), raw=False)
assert p['training']['distilled_from'] == ['gate=$P/gate.gate'], p['training']['distilled_from']
"
}

@test "student errors: one line, the right status, no output" {
  expect_error 2 ppo-train -t courses.mp --distill-expert flat="$P/flat.policy"
  expect_error 2 ppo-train -t courses.mp --student-stride 2
  expect_error 2 ppo-train -t courses.mp --encoder-kernel 2
  # No teacher for the stairs-up ground of these courses.
  expect_error 2 ppo-train -t courses.mp --distill-expert flat="$P/flat.policy" --student-frames 2 \
    --wheel-action-scale 5 -n 1
  # A kernel longer than the history's 3 frames.
  expect_error 2 ppo-train -t courses.mp --student-frames 2 --encoder-kernel 4 --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --student-frames 2 --gate-expert flat="$P/flat.policy"
  expect_error 2 ppo-train -t courses.mp --init-policy student.policy --student-frames 2
  # A student keeps its own history: it cannot be one of a gate's experts.
  expect_error 2 ppo-train -t courses.mp --gate-expert flat=student.policy --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --distill-expert flat="$P/flat.policy" --distill-expert stairs-up=student.policy \
    --student-frames 2 --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --distill-gate "$P/gate.gate" --distill-expert flat="$P/flat.policy" \
    --student-frames 2 --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --distill-gate "$P/gate.gate" --wheel-action-scale 5 -n 1
  expect_error 1 ppo-train -t courses.mp --distill-gate "$P/flat.policy" --student-frames 2 --wheel-action-scale 5 -n 1
  # The teacher's term needs a teacher, and a coefficient in range.
  expect_error 2 ppo-train -t courses.mp --init-policy student.policy --distill-coef 1 --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --init-policy student.policy --distill-gate "$P/gate.gate" --distill-coef nan \
    --wheel-action-scale 5 -n 1
  expect_error 2 ppo-train -t courses.mp --init-policy student.policy --distill-gate "$P/gate.gate" --distill-coef 101 \
    --wheel-action-scale 5 -n 1
  # A teacher needs a student: a plain policy cannot be distilled into.
  expect_error 2 ppo-train -t courses.mp --init-policy "$P/flat.policy" --distill-gate "$P/gate.gate" --wheel-action-scale 5 -n 1
}
