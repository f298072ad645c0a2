#!/usr/bin/env bats
# scripts/selector-refit.sh, the paper's selector refitted on random courses with the mixture acting, on a tiny grid:
# each round's mixture runs the previous round's fit and each fit reads every round's windows so far; a rerun keeps
# every file; --measure appends one row a part (the oracle switches once a change, one step late); usage errors.

load test_helper

setup_file() {
  export D="$BATS_FILE_TMPDIR"
  ROWS=1 COLS=2 EPISODES=1 EPISODE_LENGTH=6 "$ROOT/scripts/selector-refit.sh" "$D/fit" 0.5 2 2> "$D/fit.err"
}

# The selector a rollout's header names.
header_selector() {
  /usr/bin/python3 -c 'import msgpack, sys
print(next(msgpack.Unpacker(open(sys.argv[1], "rb"), raw=False))["controller_settings"]["selector"])' "$1"
}

# The number of training windows a selector-fit report's first line counts.
training_windows() {
  sed -n '1s/^windows: \([0-9]*\) training.*/\1/p' "$1"
}

@test "selector-refit.sh: round 2's mixture runs round 1's fit, round 2 fits both rounds' windows, the last fit ships" {
  cd "$D/fit"
  [ "$(header_selector windows-r1.rollout)" = share/policies/terrain.selector ] || fail "round 1: $(header_selector windows-r1.rollout)"
  [ "$(header_selector windows-r2.rollout)" = "$D/fit/round-1.selector" ] || fail "round 2: $(header_selector windows-r2.rollout)"
  local w1 w2
  w1=$(training_windows round-1.report) w2=$(training_windows round-2.report)
  [ "$w1" -gt 0 ] && [ "$w2" -gt "$w1" ] || fail "training windows: round 1 $w1, round 2 $w2"
  cmp round-2.selector terrain-courses.selector
  ! cmp -s round-1.selector round-2.selector || fail "round 2's fit is round 1's"
  grep -q '^moe ' round-2.success
}

@test "selector-refit.sh: a rerun keeps every file and runs nothing again" {
  cd "$D/fit"
  local before
  before=$(sha256sum ./*)
  run --separate-stderr env ROWS=1 COLS=2 EPISODES=1 EPISODE_LENGTH=6 "$ROOT/scripts/selector-refit.sh" "$D/fit" 0.5 2
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  [[ "$stderr" != *"the mixture with"* && "$stderr" != *"selector-fit on"* ]] || fail "ran again: $stderr"
  [ "$(sha256sum ./*)" = "$before" ] || fail "files changed"
}

@test "selector-refit.sh --measure: one row a part, the header's columns; the oracle switches once a change, one step late" {
  local m="$BATS_TEST_TMPDIR/m"
  ROWS=3 COLS=1 EPISODE_LENGTH=3 MEASURE_SEED=5 "$ROOT/scripts/selector-refit.sh" --measure "$m" orc oracle
  run cat "$m/measure.csv"
  [ "${#lines[@]}" -eq 3 ] || fail "$output"
  [ "${lines[0]}" = "name,set,part,episodes,successes,success_rate,ci95_low,ci95_high,selection_accuracy,switches_per_change,changes,resolved,mean_delay_s,max_delay_s,switches_per_episode,steps" ]
  [[ "${lines[1]}" == orc,grid5,1-2,2,* ]] || fail "${lines[1]}"
  [[ "${lines[2]}" == orc,grid5,3-3,1,* ]] || fail "${lines[2]}"
  local row
  for row in "${lines[1]}" "${lines[2]}"; do
    IFS=, read -r _ _ _ _ _ _ _ _ accuracy per_change changes resolved delay _ _ steps <<< "$row"
    [ "$changes" -gt 0 ] && [ "$resolved" = "$changes" ] || fail "$row: changes $changes, resolved $resolved"
    [ "$per_change" = 1.0000 ] || fail "$row: switches per change $per_change"
    [ "$delay" = 0.02 ] || fail "$row: delay $delay"
    awk -v a="$accuracy" -v c="$changes" -v s="$steps" 'BEGIN { exit !(a >= 1 - c / s - 1e-9 && a < 1) }' \
      || fail "$row: accuracy $accuracy, $changes changes in $steps steps"
  done
  # Measured again: the rows already there are kept, none added.
  ROWS=3 COLS=1 EPISODE_LENGTH=3 MEASURE_SEED=5 "$ROOT/scripts/selector-refit.sh" --measure "$m" orc oracle
  [ "$(wc -l < "$m/measure.csv")" -eq 3 ]
  [ -z "$(find "$m" -name '*.rollout')" ] || fail "step records left: $(ls "$m")"
}

@test "selector-refit.sh: a wrong call exits 2 with the usage line and writes nothing" {
  enter_run_dir
  local call
  for call in "" "out" "out 0.5 2 extra" "--measure out name"; do
    # shellcheck disable=SC2086
    run --separate-stderr "$ROOT/scripts/selector-refit.sh" $call
    [ "$status" -eq 2 ] || fail "'$call': exit $status"
    [[ "$stderr" == "usage: scripts/selector-refit.sh "* ]] || fail "'$call': $stderr"
  done
  SET=other run --separate-stderr "$ROOT/scripts/selector-refit.sh" --measure "$PWD/m" name oracle
  [ "$status" -eq 2 ] && [[ "$stderr" == "usage: "* ]] || fail "SET=other: exit $status: $stderr"
  [ ! -e m ] || fail "SET=other: made m"
  [ ! -e "$ROOT/out" ] || fail "wrote out in the tree"
}
