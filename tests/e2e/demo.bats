#!/usr/bin/env bats
# make demo's main job (scripts/demo.sh) on the shipped policies and selector, with few episodes: the table it
# prints is the one it writes, and every figure in it is the records it names counted (check_demo_table.py reads
# the msgpack streams itself, not through metrics).

load test_helper

setup_file() {
  export D="$BATS_FILE_TMPDIR/demo"
  export CHECK="$BATS_TEST_DIRNAME/check_demo_table.py"
  DEMO_OUT="$D" DEMO_EPISODES=3 DEMO_GRID_EPISODES=0 DEMO_OTHER=0 "$BATS_TEST_DIRNAME/../../scripts/demo.sh" \
    > "$BATS_FILE_TMPDIR/stdout" 2> "$BATS_FILE_TMPDIR/stderr"
}

@test "the demo prints the mixture's table beside the oracle, the best single policy, the generalist, the gate and the student" {
  run cat "$BATS_FILE_TMPDIR/stdout"
  assert_line --regexp '^controller +episodes +successes +success_rate +ci95_low +ci95_high +falls +selection_accuracy'
  assert_line --regexp '^mixture +3 +[0-3] '
  assert_line --regexp '^oracle +3 '
  assert_line --regexp '^best single \([a-z-]+\) +3 '
  assert_line --regexp '^generalist +3 '
  assert_line --regexp '^Best on this course: [a-z() -]+ \([0-9]+ % success\)\.$'
  # The printed table and the written one hold the same rows (and a gate's, when one ships).
  local rows=4
  if [ -f "$BATS_TEST_DIRNAME/../../share/policies/gate.gate" ]; then
    assert_line --regexp '^gate +3 +[0-3] '
    rows=$((rows + 1))
  fi
  if [ -f "$BATS_TEST_DIRNAME/../../share/policies/student.policy" ]; then
    assert_line --regexp '^student +3 +[0-3] '
    rows=$((rows + 1))
  fi
  [ "$(grep -c '' "$D/results.csv")" -eq $((rows + 1)) ]
  [ "$(grep -c '^|' "$D/results.md")" -eq $((rows + 2)) ]
}

@test "the demo's table is the records it names counted" {
  run /usr/bin/python3 "$CHECK" "$D"
  assert_success
  assert_output ""
}

@test "a table that disagrees with its records is caught" {
  cd "$BATS_TEST_TMPDIR"
  cp -r "$D" altered
  # One more success for the mixture than its records hold.
  awk -F, 'BEGIN { OFS = "," } $1 == "mixture" { $3 = $3 + 1 } { print }' "$D/results.csv" > altered/results.csv
  run /usr/bin/python3 "$CHECK" altered
  assert_failure
  assert_output --partial "mixture: successes is"
}

@test "the demo draws the expert over time and the side view of a crossing" {
  cd "$BATS_TEST_TMPDIR"
  for f in selection crossing course; do
    [ "$(head -c 4 "$D/$f.png" | od -An -c | tr -d ' ')" = '211PNG' ]
  done
}

@test "the demo writes that crossing as a self-contained 3-D page with the mixture's labels" {
  [ -s "$D/replay.html" ]
  # three.js inlined, nothing fetched at view time, and the acting experts among the page's data.
  grep -q 'REVISION' "$D/replay.html"
  run grep -E '<script[^>]+src=|https?://[^"]*\.js' "$D/replay.html"
  assert_failure
  grep -q 'stairs-up' "$D/replay.html"
}

@test "metrics summary draws no figure: --plot is a usage error" {
  cd "$BATS_TEST_TMPDIR"
  run --separate-stderr metrics summary "$D/course-moe.rollout" --plot x.png
  assert_failure 2
  [ "${#stderr_lines[@]}" -eq 1 ]
  [ ! -e x.png ]
}

# The width and height of a PNG, from its IHDR chunk.
png_size() {
  od -An -tu1 -j16 -N8 "$1" | awk '{ printf "%dx%d\n", $1 * 16777216 + $2 * 65536 + $3 * 256 + $4, $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'
}

@test "metrics success --plot: one panel per terrain kind, against step height and slope" {
  cd "$BATS_TEST_TMPDIR"
  terrain-gen --type stairs --direction up --rows 2 --cols 1 --tile-size 4 -o stairs.mp
  terrain-gen --type slope --direction up --rows 2 --cols 1 --tile-size 4 -o slope.mp
  for t in stairs slope; do
    rollout --policy "$BATS_TEST_DIRNAME/../../share/policies/flat.policy" --terrain $t.mp --episode-length 4 \
      --summary-only -o $t.rollout
  done
  run metrics success stairs.rollout slope.rollout --by controller,terrain,direction,level --plot kinds.png
  assert_success
  [ "$(png_size kinds.png)" = 1000x380 ]   # two panels side by side
  metrics success stairs.rollout --by controller,level --plot one.png
  [ "$(png_size one.png)" = 1000x600 ]     # no terrain grouped: one panel
}

@test "metrics curve --plot: one panel per field" {
  cd "$BATS_TEST_TMPDIR"
  log="$BATS_TEST_DIRNAME/../../share/policies/generalist-train.trainlog"
  metrics curve "$log" --plot three.png > /dev/null
  [ "$(png_size three.png)" = 1500x380 ]
  metrics curve "$log" --fields success_rate --plot one.png > /dev/null
  [ "$(png_size one.png)" = 1000x600 ]
}
