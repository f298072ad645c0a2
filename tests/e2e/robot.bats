#!/usr/bin/env bats
# Robot files end to end: Unitree Go2-W (robots/go2w.toml) stands at its default pose and drives, trains for three
# iterations and rolls out; policies record their robot file, moe-run refuses experts of two robots, and a bad
# robot file is one line naming the file and the key.

load test_helper

setup() {
  enter_run_dir
  GO2W="$ROOT/robots/go2w.toml"
}

# Height (m) and tilt (degrees) of the base in the last step record of a JSON trajectory (its header and end record
# set aside).
height_and_tilt() {
  records "$1" | /usr/bin/python3 -c "
import json, math, sys
r = [json.loads(l) for l in sys.stdin][-1]
w, x, y, z = r['base_quat']
print('%.3f %.1f' % (r['base_pos'][2], math.degrees(math.acos(max(-1.0, min(1.0, 1 - 2 * (x * x + y * y)))))))"
}

@test "Go2-W holds its default pose: the base stays near its spawn height, level" {
  wheely-sim --robot "$GO2W" --mode hold --duration 5 --json -o hold.json
  read -r z tilt < <(height_and_tilt hold.json)
  # Spawned at 0.42 m, the wheels 2 cm clear of the ground: it drops onto them and stays within 4 cm, within 3 deg.
  /usr/bin/python3 -c "assert 0.38 <= $z <= 0.42 and $tilt <= 3, ($z, $tilt)"
  [ "$(head -n 1 hold.json | jq -r '.joint_names[1]')" = FL_thigh_joint ]
  [ "$(head -n 1 hold.json | jq '.default_joint_pos[1:3]' -c)" = "[0.8,-1.5]" ]
  [ "$(head -n 1 hold.json | jq '.control.leg_kp')" = 80 ]
  [ "$(head -n 1 hold.json | jq -r '.args.robot')" = "$GO2W" ]
}

@test "Go2-W drives forward under a constant wheel command and stays upright" {
  wheely-sim --robot "$GO2W" --mode drive --wheel-speed 10 --duration 4 --json -o drive.json
  read -r z tilt < <(height_and_tilt drive.json)
  x=$(records drive.json | tail -n 1 | jq '.base_pos[0]')
  # 10 rad/s on 0.086 m wheels is 0.86 m/s: more than 2 m in 4 s once it is rolling.
  /usr/bin/python3 -c "assert $x > 2.0 and 0.36 <= $z <= 0.44 and $tilt <= 5, ($x, $z, $tilt)"
}

@test "a 3-iteration Go2-W policy records its robot file and rolls out" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 4 -o flat.mp
  ppo-train --robot "$GO2W" -t flat.mp -o go2w.policy -l log.jsonl --json -n 3 --num-envs 8 --steps-per-env 8 \
    --hidden 32,32 --episode-length 4 --threads 2 --seed 3
  /usr/bin/python3 - "$GO2W" <<'PY'
import msgpack, sys
with open('go2w.policy', 'rb') as f:
    recs = list(msgpack.Unpacker(f, raw=False))
p = recs[-1] if 'robot' in recs[-1] else recs[0]
robot = p['robot']
assert robot['name'] == 'go2w_description', robot['name']
assert robot['file'] == open(sys.argv[1]).read(), 'robot.file is not the robot file'
assert p['sim']['leg-kp'] == 80 and p['sim']['spawn-height'] == 0.42, p['sim']
PY
  rollout --policy go2w.policy --terrain flat.mp --episodes-per-tile 2 --episode-length 3 --threads 2 --json -o r.jsonl
  [ "$(head -n 1 r.jsonl | jq -r '.joint_names[12]')" = FL_foot_joint ]
  [ "$(tail -n +2 r.jsonl | jq -s '[.[] | select(.kind == "episode")] | length')" -eq 4 ]
}

@test "moe-run refuses experts trained on two robots" {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o f3.mp
  ppo-train --robot "$GO2W" -t f3.mp -o go2w.policy -n 1 --num-envs 4 --minibatches 2 --steps-per-env 8 --threads 1 \
    -l a.log 2> /dev/null
  terrain-gen --course "flat@3,stairs-up:2@3" -o course.mp
  expect_error 1 moe-run --oracle --expert flat=go2w.policy --expert stairs-up="$ROOT/share/policies/stairs-up.policy" \
    --terrain course.mp
  [[ "$stderr" == *"another robot"* ]] || fail "message does not say why: $stderr"
}

@test "a selector records the robot its histories came from; moe-run refuses it for another robot's experts" {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o f3.mp
  terrain-gen --type stairs --direction up --rows 1 --cols 1 --tile-size 3 -o s3.mp
  ppo-train --robot "$GO2W" -t f3.mp -o go2w.policy -n 1 --num-envs 4 --minibatches 2 --steps-per-env 8 --threads 1 \
    -l a.log 2> /dev/null
  for t in f3 s3; do
    rollout --policy go2w.policy --terrain $t.mp --episodes-per-tile 2 --episode-length 3 --history 1 --history-every 0.25 \
      --summary-only --threads 1 -o h-$t.mp
  done
  selector-fit h-f3.mp h-s3.mp --epochs 2 --batch 8 --seed 3 -q -o go2w.selector > /dev/null
  [ "$(/usr/bin/python3 -c "import msgpack; print(msgpack.unpackb(open('go2w.selector', 'rb').read(), raw=False)['robot'])")" \
    = go2w_description ]
  terrain-gen --course "flat@3,stairs-up:2@3" -o course.mp
  P="$ROOT/share/policies"
  expect_error 1 moe-run --selector go2w.selector --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" \
    --terrain course.mp
  [[ "$stderr" == *"go2w.selector: the selector was fitted on robot 'go2w_description', the experts drive 'wheely'" ]] \
    || fail "$stderr"
}

@test "a bad robot file: one line naming the file, its line and the key, exit 1" {
  sed 's/^leg_kp = 80$/leg_kp = sixty/' "$GO2W" > bad.toml
  sed -i 's|^urdf = "go2w/go2w.urdf"|urdf = "'"$ROOT"'/robots/go2w/go2w.urdf"|' bad.toml
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o f3.mp
  for program in wheely-sim ppo-train rollout; do
    args=(--robot bad.toml -o out.mp)
    [ "$program" = ppo-train ] && args+=(-t f3.mp)
    [ "$program" = rollout ] && args+=(--controller bezier --terrain f3.mp)
    run --separate-stderr "$program" "${args[@]}"
    [ "$status" -eq 1 ] || fail "$program: exit $status: $stderr"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$program: more than one line: $stderr"
    [[ "$stderr" == "$program: bad.toml:"*": gains.leg_kp: expected a finite number, got 'sixty'" ]] || fail "$stderr"
    [ ! -e out.mp ] || fail "$program left out.mp behind"
  done
  run --separate-stderr wheely-sim --robot missing.toml -o out.mp
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"missing.toml"* ]] || fail "$stderr"
}
