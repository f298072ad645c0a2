#!/usr/bin/env bats
# Changing terrain: terrain-gen --random-courses | ppo-train --gate-expert | moe-run --gate | metrics gate on a tiny
# grid of courses with the shipped flat and stairs-up experts; a resumed gate run equals an uninterrupted one; a gate
# trained on from its file with its experts; a gate taught the kind under it; an ensemble of a gate and a policy; one-line errors for bad inputs, the
# training scripts' too.

load test_helper

setup_file() {
  export P="$BATS_TEST_DIRNAME/../../share/policies"
  export D="$BATS_FILE_TMPDIR"
  cd "$D"
  terrain-gen --random-courses --kinds flat,stairs-up --rows 2 --cols 3 --segments 3 --segment-length 2,3 --seed 4 \
    -o courses.mp
  ppo-train -t courses.mp --gate-expert flat="$P/flat.policy" --gate-expert stairs-up="$P/stairs-up.policy" \
    --wheel-action-scale 5 --gate-frames 2 --gate-stride 3 --hidden 16 --num-envs 8 --steps-per-env 8 -n 4 \
    --seed 2 --threads 1 -o gate.gate -l gate.log 2> train.err
}

setup() {
  cd "$D"
}

@test "terrain-gen --random-courses: rows of courses at their levels, every tile starting with its spawn segment" {
  terrain-gen --random-courses --kinds flat,stairs-up --rows 2 --cols 3 --segments 3 --segment-length 2,3 --seed 4 \
    --json -o courses.jsonl
  run jq -r 'select(.format) | [.mode, .rows, .cols, .kinds, .segments, (.courses | length)] | join(" ")' courses.jsonl
  assert_output "courses 2 3 flat,stairs-up 3 6"
  # 6 tiles x (spawn + 3 segments + end); the segments of row 1 are at level 2; both kinds meet in both orders.
  [ "$(jq -c 'select(.kind == "segment")' courses.jsonl | wc -l)" -eq 30 ]
  [ "$(jq -r 'select(.kind == "segment" and .row == 1) | .level' courses.jsonl | sort -u)" = 2 ]
  run jq -r 'select(.format) | .courses[]' courses.jsonl
  [[ "$output" == *"flat:1@"*",stairs-up:1@"* ]]
  [[ "$output" == *"stairs-up:1@"*",flat:1@"* ]]
}

@test "ppo-train --gate-expert writes a gate file with both experts embedded and logs the gate's entropy" {
  [ -s gate.gate ]
  /usr/bin/python3 - <<'PY'
import msgpack
g = msgpack.unpackb(open("gate.gate", "rb").read(), raw=False)
assert g["format"] == "wheely.gate", g["format"]
assert g["layout"] == {"experts": 2, "frames": 2, "stride": 3}, g["layout"]
assert [e["kind"] for e in g["experts"]] == ["flat", "stairs-up"]
assert all(e["policy"][:1] and isinstance(e["policy"], bytes) for e in g["experts"])
assert g["actor"]["inputs"] == 3 * 52 and g["actor"]["outputs"] == 2, g["actor"]
PY
  run metrics curve gate.log --fields gate_entropy -f csv
  [ "$status" -eq 0 ]
  # Two experts: the entropy lies in (0, log 2].
  awk -F, 'NR > 1 && ($3 <= 0 || $3 > 0.6932) { exit 1 }' <<< "$output"
}

@test "moe-run --gate: step records carry weights that sum to 1; metrics gate and selection read them" {
  moe-run --gate gate.gate --terrain courses.mp --tiles 0,4 --episodes-per-tile 1 --episode-length 20 --seed 3 \
    --threads 1 -o run.mp
  run metrics gate run.mp -f csv
  [ "$status" -eq 0 ]
  [[ "${lines[0]}" == "controller,terrain_kind,steps,top_is_truth,entropy,w_flat,w_stairs-up" ]]
  [[ "$output" == *",flat,"* ]]
  /usr/bin/python3 - <<'PY'
import msgpack
steps = [r for r in msgpack.Unpacker(open("run.mp", "rb"), raw=False) if r.get("kind") == "step"]
assert steps
for r in steps:
    assert abs(sum(r["gate_weights"]) - 1) < 1e-5, r["gate_weights"]
    assert r["gate_top"] in ("flat", "stairs-up")
PY
  run metrics selection run.mp -f csv
  [ "$status" -eq 0 ]
  moe-run --gate gate.gate --top-k 1 --terrain courses.mp --tiles 0 --episodes-per-tile 1 --episode-length 5 --seed 3 \
    --threads 1 -o top1.mp
  /usr/bin/python3 -c "
import msgpack
for r in msgpack.Unpacker(open('top1.mp', 'rb'), raw=False):
    if r.get('kind') == 'step': assert sorted(r['gate_weights']) == [0.0, 1.0], r['gate_weights']
"
}

@test "a gate run resumed from its checkpoint writes the bytes of the run it continues" {
  args=(-t courses.mp --gate-expert flat="$P/flat.policy" --gate-expert stairs-up="$P/stairs-up.policy"
        --wheel-action-scale 5 --gate-frames 2 --gate-stride 3 --hidden 16 --num-envs 8 --steps-per-env 8 --seed 5
        --threads 1 --checkpoint-every 2)
  ppo-train "${args[@]}" -n 4 -o whole.gate 2> /dev/null
  ppo-train "${args[@]}" -n 2 --checkpoint ck -o half.gate 2> /dev/null
  ppo-train "${args[@]}" -n 4 --checkpoint ck --resume ck -o resumed.gate 2> /dev/null
  # The files differ only in their recorded command lines.
  /usr/bin/python3 - <<'PY'
import msgpack
a, b = (msgpack.unpackb(open(f, "rb").read(), raw=False) for f in ("whole.gate", "resumed.gate"))
assert a.pop("args") != b.pop("args")
assert a == b, [k for k in a if a[k] != b.get(k)]
PY
}

@test "ppo-train --init-gate --expert-lr-scale: the experts learn with the gate, the file embeds them, moe-run runs it" {
  args=(-t courses.mp --init-gate gate.gate --wheel-action-scale 5 --hidden 16 --num-envs 8 --steps-per-env 8 --seed 6
        --threads 1)
  # Frozen experts (scale 0) stay byte for byte the files they came from; trained ones change their actor only.
  ppo-train "${args[@]}" -n 2 -o frozen.gate 2> /dev/null
  ppo-train "${args[@]}" -n 2 --expert-lr-scale 0.5 --critic-warmup 1 --checkpoint-every 1 --checkpoint tuned.ck \
    -o tuned.gate 2> /dev/null
  /usr/bin/python3 - "$P" <<'PY'
import msgpack, sys
load = lambda b: msgpack.unpackb(b, raw=False)
start, frozen, tuned = (load(open(f, "rb").read()) for f in ("gate.gate", "frozen.gate", "tuned.gate"))
# The warm start: the gate's own network moved on from the initial gate's in both runs.
assert frozen["actor"]["params"] != start["actor"]["params"] and tuned["actor"]["params"] != start["actor"]["params"]
for s, f, t in zip(start["experts"], frozen["experts"], tuned["experts"]):
    assert f["policy"] == s["policy"], s["kind"]
    before, after = load(s["policy"]), load(t["policy"])
    assert [k for k in before if before[k] != after[k]] == ["actor", "training"], s["kind"]
    assert after["actor"]["params"] != before["actor"]["params"]
    assert after["training"]["fine_tuned"] == {"under_gate": "courses", "iterations": 2, "seed": 6, "expert_lr_scale": 0.5}
PY
  # The critic warm-up held the experts: the checkpoint after iteration 1 still has their initial networks.
  ppo-train "${args[@]}" -n 1 --expert-lr-scale 0.5 --critic-warmup 1 -o held.gate 2> /dev/null
  /usr/bin/python3 -c "
import msgpack
load = lambda b: msgpack.unpackb(b, raw=False)
s, h = (load(open(f, 'rb').read()) for f in ('gate.gate', 'held.gate'))
for a, b in zip(s['experts'], h['experts']): assert load(a['policy'])['actor'] == load(b['policy'])['actor']
"
  moe-run --gate tuned.gate --terrain courses.mp --tiles 0 --episodes-per-tile 1 --episode-length 5 --seed 3 \
    --threads 1 -o tuned.mp
  [ -s tuned.mp ]
  expect_error 2 ppo-train "${args[@]}" --gate-frames 3 -n 1
  expect_error 2 ppo-train "${args[@]}" --gate-expert rough-down="$P/rough-down.policy" -n 1
  expect_error 2 ppo-train "${args[@]}" --gate-expert flat="$P/flat.policy" --gate-frames 2 -n 1
  expect_error 1 ppo-train "${args[@]}" --gate-expert flat="$P/go2w/flat.policy" -n 1
  expect_error 2 ppo-train "${args[@]}" --init-policy "$P/flat.policy" -n 1
  expect_error 2 ppo-train "${args[@]}" --hidden 8 -n 1
  expect_error 2 ppo-train -t courses.mp --expert-lr-scale 0.1 -n 1
  expect_error 2 ppo-train "${args[@]}" --expert-lr-scale 2 -n 1
  expect_error 1 ppo-train -t courses.mp --init-gate "$P/flat.policy" -n 1
}

@test "ppo-train --init-gate --gate-expert: that kind's expert replaced by the file, the others and their order kept" {
  ppo-train -t courses.mp --init-gate gate.gate --gate-expert stairs-up="$P/slope-up.policy" --wheel-action-scale 5 \
    --hidden 16 --num-envs 8 --steps-per-env 8 --seed 6 --threads 1 -n 1 -o swapped.gate 2> /dev/null
  /usr/bin/python3 - "$P" <<'PY'
import msgpack, sys
P = sys.argv[1]
start, swapped = (msgpack.unpackb(open(f, "rb").read(), raw=False) for f in ("gate.gate", "swapped.gate"))
assert [e["kind"] for e in swapped["experts"]] == ["flat", "stairs-up"]
assert swapped["experts"][0] == start["experts"][0]
assert swapped["experts"][1]["source"] == P + "/slope-up.policy", swapped["experts"][1]["source"]
assert swapped["experts"][1]["policy"] == open(P + "/slope-up.policy", "rb").read()
assert swapped["layout"] == start["layout"]
PY
}

@test "ppo-train --gate-label-coef: the gate learns to weigh the labelled kind's expert there; the log holds the term" {
  # 50 steps a robot an iteration, so that robots reach the stairs; a fixed rate, so that 6 iterations teach it.
  args=(-t courses.mp --init-gate gate.gate --wheel-action-scale 5 --hidden 16 --num-envs 8 --steps-per-env 50 --seed 6
        --threads 1 -n 6 --adaptive-lr false --learning-rate 3e-3)
  ppo-train "${args[@]}" --gate-label-coef 20 --gate-label-kinds stairs-up -l labelled.log -o labelled.gate 2> /dev/null
  ppo-train "${args[@]}" -l plain.log -o plain.gate 2> /dev/null
  run metrics curve labelled.log --fields gate_label_loss,gate_labelled -f csv
  [ "$status" -eq 0 ]
  # The cross-entropy per labelled sample falls over the run; some samples, never all, are on stairs up.
  awk -F, 'NR > 1 && ($4 < 0 || $4 >= 1) { exit 1 }
           NR > 1 && $4 > 0 { r = $3 / $4; if (!n++) first = r; last = r }
           END { exit !(n >= 2 && last < 0.1 * first) }' <<< "$output"
  # A gate run without labels logs no such term.
  run metrics curve plain.log --fields gate_label_loss -f csv
  [ "$status" -eq 1 ]
  [[ "$output" == *"field 'gate_label_loss'"* ]]
  # On stairs-up ground the taught gate weighs the stairs-up expert more than the untaught one does.
  for g in labelled plain; do
    moe-run --gate $g.gate --terrain courses.mp --episodes-per-tile 1 --episode-length 20 --seed 3 --threads 1 -o $g.mp
  done
  /usr/bin/python3 - <<'PY'
import msgpack
def stairs_weight(f):
    w = [r["gate_weights"][1] for r in msgpack.Unpacker(open(f, "rb"), raw=False)
         if r.get("kind") == "step" and r["terrain_kind"] == "stairs-up"]
    assert w, f
    return sum(w) / len(w)
taught, plain = stairs_weight("labelled.mp"), stairs_weight("plain.mp")
assert taught > plain + 0.1, (taught, plain)
PY
  expect_error 2 ppo-train "${args[@]}" --gate-label-kinds stairs-up
  expect_error 2 ppo-train "${args[@]}" --gate-label-after 0.5
  expect_error 2 ppo-train "${args[@]}" --gate-label-coef 1 --gate-label-after -1
  expect_error 2 ppo-train "${args[@]}" --gate-label-coef 1 --gate-label-kinds rough-down
  expect_error 2 ppo-train "${args[@]}" --gate-label-coef 1 --gate-label-kinds stairs
  expect_error 2 ppo-train "${args[@]}" --gate-label-coef -1
  expect_error 2 ppo-train -t courses.mp --gate-label-coef 1 -n 1
}

@test "moe-run --ensemble: a gate and a policy acting together; two copies of one gate act as that gate" {
  moe-run --ensemble gate.gate --ensemble "$P/flat.policy" --terrain courses.mp --tiles 0 --episodes-per-tile 1 \
    --episode-length 5 --seed 3 --threads 1 -o ens.mp
  /usr/bin/python3 - <<'PY'
import msgpack
recs = list(msgpack.Unpacker(open("ens.mp", "rb"), raw=False))
h = recs[0]
assert h["controller"] == "ensemble", h["controller"]
assert [m["kind"] for m in h["controller_settings"]["members"]] == ["gate", "policy"], h["controller_settings"]
steps = [r for r in recs if r.get("kind") == "step"]
assert steps and all(abs(sum(r["gate_weights"]) - 1) < 1e-5 for r in steps)
assert all(r["ensemble_spread"] >= 0 for r in steps) and any(r["ensemble_spread"] > 0 for r in steps)
PY
  moe-run --ensemble gate.gate --ensemble gate.gate --terrain courses.mp --tiles 0 --episodes-per-tile 1 \
    --episode-length 5 --seed 3 --threads 1 -o twice.mp
  moe-run --gate gate.gate --terrain courses.mp --tiles 0 --episodes-per-tile 1 --episode-length 5 --seed 3 \
    --threads 1 -o once.mp
  /usr/bin/python3 - <<'PY'
import msgpack
def steps(f):
    return [r for r in msgpack.Unpacker(open(f, "rb"), raw=False) if r.get("kind") == "step"]
a, b = steps("twice.mp"), steps("once.mp")
assert len(a) == len(b) > 0
assert all(x["action"] == y["action"] and x["base_pos"] == y["base_pos"] for x, y in zip(a, b))
assert all(x["ensemble_spread"] == 0 for x in a)
PY
}

@test "gate errors: one line, the right status, no output" {
  expect_error 2 moe-run --ensemble gate.gate --terrain courses.mp
  expect_error 2 moe-run --ensemble gate.gate --ensemble "$P/flat.policy" --gate gate.gate --terrain courses.mp
  expect_error 2 moe-run --ensemble gate.gate --ensemble "$P/flat.policy" --selector "$P/terrain.selector" --terrain courses.mp
  expect_error 1 moe-run --ensemble gate.gate --ensemble courses.mp --terrain courses.mp
  expect_error 1 moe-run --ensemble gate.gate --ensemble "$P/go2w/flat.policy" --terrain courses.mp
  expect_error 2 moe-run --gate gate.gate --selector "$P/terrain.selector" --terrain courses.mp
  expect_error 2 moe-run --top-k 1 --selector "$P/terrain.selector" --expert flat="$P/flat.policy" --terrain courses.mp
  expect_error 2 moe-run --gate gate.gate --top-k 3 --terrain courses.mp
  expect_error 1 moe-run --gate "$P/flat.policy" --terrain courses.mp
  expect_error 2 ppo-train -t courses.mp --gate-frames 3
  expect_error 2 ppo-train -t courses.mp --gate-expert flat="$P/flat.policy" --gate-expert flat="$P/flat.policy"
  # The experts' simulator settings (wheel action scale 5) must be the run's.
  expect_error 2 ppo-train -t courses.mp --gate-expert flat="$P/flat.policy" -n 1
  expect_error 2 terrain-gen --random-courses --segment-length 0.2,0.5
  expect_error 2 terrain-gen --random-courses --type flat
  expect_error 2 terrain-gen --segments 3
}

@test "train-gate.sh and train-student.sh: an EXPERT_DIR without the seven experts exits 2 naming the file" {
  mkdir -p few && cp "$P/flat.policy" few/
  EXPERT_DIR="$D/few" run --separate-stderr "$ROOT/scripts/train-gate.sh" gate-few 1 1
  [ "$status" -eq 2 ] || fail "train-gate.sh: exit $status, expected 2 (stderr: $stderr)"
  [ "$stderr" = "train-gate.sh: no expert file '$D/few/stairs-up.policy'" ] || fail "train-gate.sh: $stderr"
  [ -z "$(ls gate-few)" ] || fail "train-gate.sh: wrote $(ls gate-few)"
  TEACHER=experts EXPERT_DIR="$D/few" run --separate-stderr "$ROOT/scripts/train-student.sh" student-few 1 1 0
  [ "$status" -eq 2 ] || fail "train-student.sh: exit $status, expected 2 (stderr: $stderr)"
  [ "$stderr" = "train-student.sh: no expert file '$D/few/stairs-up.policy'" ] || fail "train-student.sh: $stderr"
  [ -z "$(ls student-few)" ] || fail "train-student.sh: wrote $(ls student-few)"
  EXPERT_DIR="$D/few:$D/none" run --separate-stderr "$ROOT/scripts/train-gate.sh" gate-few 1 1
  [ "$status" -eq 2 ] || fail "train-gate.sh, two folders: exit $status, expected 2 (stderr: $stderr)"
  [ "$stderr" = "train-gate.sh: no expert file 'stairs-up.policy' in any of '$D/few:$D/none'" ] || fail "$stderr"
}

@test "expert_flags: folders separated by colons are searched in order for each kind's file" {
  mkdir -p first && cp "$P/rough-down.policy" first/
  run bash -c ". '$ROOT/scripts/mixture.sh' && expert_flags '$D/first:$P' --gate-expert"
  [ "$status" -eq 0 ]
  [ "${#lines[@]}" -eq 14 ]
  [ "${lines[1]}" = "flat=$P/flat.policy" ]
  [ "${lines[13]}" = "rough-down=$D/first/rough-down.policy" ]
  [ "$(printf '%s\n' "${lines[@]}" | grep -c -- '^--gate-expert$')" -eq 7 ]
}
