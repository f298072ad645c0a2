#!/usr/bin/env bats
# metrics replay: one self-contained HTML page per episode. Headless Chromium loads a page made from a short
# rollout and reads back what it drew; the other tests check the page's contents, its repeatability and the
# refusals of input it cannot show.

load test_helper

setup_file() {
  export ROOT
  export DATA="$BATS_FILE_TMPDIR"
  cd "$DATA"
  # A short course (flat, then stairs up) and a 2 s episode of the shipped generalist on it, twice: msgpack for
  # the page, JSON for jq (the run is deterministic, so both hold the same records).
  terrain-gen --course "flat@1,stairs-up:2@2" --seed 3 -o course.mp
  rollout --policy "$ROOT/share/policies/generalist.policy" --terrain course.mp --episode-length 2 --threads 1 -o run.mp
  rollout --policy "$ROOT/share/policies/generalist.policy" --terrain course.mp --episode-length 2 --threads 1 --json \
    -o run.jsonl
}

setup() {
  mkdir -p "$BATS_TEST_TMPDIR/run"
  cd "$BATS_TEST_TMPDIR/run"
}

# The base position of the N-th step record (from 0) of episode 0, "x y z".
stream_base() {
  jq -r --argjson n "$1" -s '[.[] | select(.kind == "step" and .episode == 0)][$n].base_pos | map(tostring) | join(" ")' \
    "$DATA/run.jsonl"
}

@test "headless Chromium draws the page without script errors, and the base where the stream has it" {
  command -v chromium > /dev/null || skip "chromium is not installed (make test installs it: DEB_PACKAGES_TEST)"
  metrics replay "$DATA/run.mp" -o page.html
  frame=60
  # The frame is one the robot has moved to: a page that drew the wrong frame would be caught.
  read -r x0 y0 z0 <<< "$(stream_base 0)"
  read -r x y z <<< "$(stream_base $frame)"
  awk -v a="$x0" -v b="$y0" -v c="$x" -v d="$y" 'BEGIN { exit !((c - a) ^ 2 + (d - b) ^ 2 > 0.05 ^ 2) }' ||
    fail "the base moved under 5 cm by frame $frame: pick a later frame"
  run timeout 180 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=800,500 --dump-dom "file://$PWD/page.html#frame=$frame"
  assert_success
  dom="$output"
  [[ "$dom" != *data-errors=* ]] || fail "script errors: $(grep -o 'data-errors="[^"]*"' <<< "$dom")"
  [[ "$dom" == *'data-ready="1"'* ]] || fail "the player never finished drawing"
  probe=$(grep -o '<div id="probe"[^>]*>' <<< "$dom")
  [[ "$probe" == *"data-frame=\"$frame\""* ]] || fail "the page drew another frame: $probe"
  attr() { sed -n "s/.* $1=\"\\([^\"]*\\)\".*/\\1/p" <<< "$probe"; }
  pixels=$(attr data-pixels) painted=$(attr data-painted) robot=$(attr data-robot-pixels)
  # The canvas is not blank: the terrain covers most of it and the robot alone a visible patch.
  [ "$pixels" -ge 300000 ] || fail "canvas of $pixels pixels"
  [ $((painted * 2)) -gt "$pixels" ] || fail "only $painted of $pixels pixels are painted"
  [ "$robot" -gt 2000 ] || fail "the robot covers only $robot pixels"
  read -r px py pz <<< "$(attr data-base-pos)"
  awk -v a="$x" -v b="$y" -v c="$z" -v d="$px" -v e="$py" -v f="$pz" \
    'BEGIN { dist = sqrt((a - d) ^ 2 + (b - e) ^ 2 + (c - f) ^ 2); print "drawn base off by " dist " m"; exit !(dist < 0.01) }' ||
    fail "drawn base ($px $py $pz) is not the stream's ($x $y $z)"
}

@test "without #frame the page plays: the shown time advances" {
  command -v chromium > /dev/null || skip "chromium is not installed (make test installs it: DEB_PACKAGES_TEST)"
  # 10 s of standing still: long enough that the clock cannot wrap to the start within the time budget.
  wheely-sim --mode hold --duration 10 -o hold.mp
  metrics replay hold.mp -o page.html
  run timeout 180 chromium --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=640,400 --virtual-time-budget=1000 --dump-dom "file://$PWD/page.html"
  assert_success
  [[ "$output" != *data-errors=* ]] || fail "script errors: $(grep -o 'data-errors="[^"]*"' <<< "$output")"
  shown=$(grep -o '<span id="time">[0-9.]*' <<< "$output" | grep -o '[0-9.]*$')
  awk -v t="$shown" 'BEGIN { exit !(t > 0.2) }' || fail "the time shown is $shown s: the page did not play"
}

@test "the page is one self-contained file: three.js inlined, every step a frame, nothing loaded from elsewhere" {
  metrics replay "$DATA/run.mp" -o page.html
  steps=$(jq -s '[.[] | select(.kind == "step" and .episode == 0)] | length' "$DATA/run.jsonl")
  grep -q "\"count\":$steps," page.html || fail "the page does not hold $steps frames"
  grep -qF "$(head -c 300 /usr/share/javascript/three/three.min.js)" page.html || fail "Debian's three.js is not inlined"
  run grep -Eo '<(script|link|img|iframe|source)[^>]* (src|href)=' page.html
  assert_failure
  # The course's boxes and the goal are there.
  grep -q '"ground":\[{"type":"flat","boxes":\[\[' page.html
  grep -q '"goal":{"center":' page.html
}

@test "the same stream gives the same bytes, from the header's terrain description or from the terrain file" {
  metrics replay "$DATA/run.mp" -o a.html
  metrics replay "$DATA/run.mp" -o b.html
  metrics replay "$DATA/run.mp" -t "$DATA/course.mp" -o c.html
  metrics replay - < "$DATA/run.mp" > d.html
  cmp a.html b.html
  cmp a.html c.html
  # From stdin only the input's name in the title differs.
  sed "s|(\\\\u003cstdin\\\\u003e)|($DATA/run.mp)|" d.html | cmp - a.html
}

@test "a moe-run stream's page carries the acting expert, the selector's choice and the true kind per frame" {
  P="$ROOT/share/policies"
  moe-run --selector "$P/terrain.selector" --expert flat="$P/flat.policy" --expert stairs-up="$P/stairs-up.policy" \
    --expert stairs-down="$P/stairs-down.policy" --expert slope-up="$P/slope-up.policy" \
    --expert slope-down="$P/slope-down.policy" --expert rough-up="$P/rough-up.policy" \
    --expert rough-down="$P/rough-down.policy" --terrain "$DATA/course.mp" --episode-length 2 --threads 1 -o moe.mp
  metrics replay moe.mp -o moe.html
  grep -q '"mixture":true' moe.html
  grep -q '"names":\["flat"' moe.html
  # Each frame has an expert (index >= 0); the first frames have no selection yet (-1).
  grep -Eq '"expert":\[0,0,' moe.html
  grep -Eq '"selected":\[-1,' moe.html
  metrics replay "$DATA/run.mp" -o plain.html
  grep -q '"mixture":false' plain.html
}

@test "a gate's stream gives each frame the gate's weights over its experts, in hundredths summing to 100" {
  moe-run --gate "$ROOT/share/policies/gate.gate" --terrain "$DATA/course.mp" --episode-length 2 --threads 1 -o gate.mp
  metrics replay gate.mp -o gate.html
  grep -q '"mixture":true' gate.html
  grep -q '"gate_experts":\["flat","stairs-up","stairs-down","slope-up","slope-down","rough-up","rough-down"\]' gate.html
  local frames weights
  frames=$(grep -o '"frames":{"count":[0-9]*' gate.html | grep -o '[0-9]*$')
  weights=$(grep -o '"gate":\[[0-9,]*\]' gate.html | tr -d '"gate:[]')
  [ "$frames" -gt 50 ] || fail "$frames frames"
  # Seven weights a frame, each rounded to a hundredth: a frame's sum is 100 within the rounding of seven.
  echo "$weights" | awk -F, -v frames="$frames" '{
    if (NF != 7 * frames) { print NF " weights for " frames " frames"; exit 1 }
    for (f = 0; f < frames; f++) { s = 0; for (e = 1; e <= 7; e++) s += $(7 * f + e)
      if (s < 97 || s > 103) { print "frame " f ": " s; exit 1 } } }' || fail "weights"
  # The frame's acting expert is the heaviest one's (the stream's gate_top).
  grep -q '"expert":\[[0-9]' gate.html
}

@test "a wheely-sim trajectory replays on the terrain tile it names" {
  terrain-gen --type stairs --direction up --rows 2 --cols 1 -o stairs.mp
  wheely-sim --terrain stairs.mp --tile 1 --mode drive --wheel-speed 10 --duration 1 -o traj.mp
  metrics replay traj.mp -o traj.html
  grep -q '"count":51,' traj.html
  grep -q '"ground":\[{"type":"stairs"' traj.html
  wheely-sim --mode hold --duration 0.5 -o plane.mp
  metrics replay plane.mp -o plane.html
  grep -q '"ground":\[\]' plane.html
}

@test "input the page cannot show is refused: one line naming the file, exit 1, no page written" {
  rollout --controller bezier --terrain "$DATA/course.mp" --episode-length 1 --summary-only -o summary.mp
  echo old > page.html
  run metrics replay summary.mp -o page.html
  assert_failure 1
  assert_output "metrics: summary.mp: no step records: expected a stream with them (rollout or moe-run without --summary-only, or wheely-sim)"
  [ "$(cat page.html)" = old ] || fail "the old page was damaged"
  run metrics replay "$DATA/run.mp" --robot "$ROOT/tests/data/pendulum.urdf" -o page.html
  assert_failure 1
  [ "${#lines[@]}" -eq 1 ]
  assert_output --partial "run.mp: header 'robot': robot 'wheely' is not"
  run metrics replay "$DATA/course.mp" -o page.html
  assert_failure 1
  assert_output --partial "course.mp: format 'wheely.terrain': expected wheely.rollout or wheely.trajectory"
  run metrics replay "$DATA/run.mp" -e 5 -o page.html
  assert_failure 1
  assert_output --partial "no step records of episode 5"
  run metrics replay "$DATA/run.mp" --three-js missing.js -o page.html
  assert_failure 1
  assert_output --partial "missing.js: cannot open three.js (install the Debian package libjs-three"
  run metrics replay "$DATA/run.mp" --frame 3
  assert_failure 2
  [ "$(cat page.html)" = old ]
  [ -z "$(find . -name '*.tmp.*')" ] || fail "temporary files left behind"
}
