#!/usr/bin/env bats
# scripts/robustness.sh end to end on a few episodes: one row a controller and one column a condition, read from
# the records it wrote; the page's table block rewritten and nothing else; rows whose files a candidate folder
# lacks left out with a line; bad settings refused.

load test_helper

setup() {
  enter_run_dir
  BUILD="$(cd "$(dirname "$(command -v rollout)")/.." && pwd)"
}

@test "robustness.sh: a row a controller from its records, the doc's block rewritten and nothing else" {
  printf 'before\n<!-- robustness:t -->\nold\n<!-- /robustness:t -->\nafter\n' > page.md
  EXPERTS=flat CLIMBER=0 COURSE_ROWS= CONDITIONS="clean latency" PER_TILE=1 THREADS=1 DOC=page.md BLOCK=t \
    run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  [ -f out/flat-clean.rollout ] && [ -f out/flat-latency.rollout ]
  # Each cell is what metrics counts in that condition's records: 20 episodes, the row's figures in order.
  local cells="" c rate
  for c in clean latency; do
    rate=$(metrics success "out/flat-$c.rollout" --by controller -f csv | tail -n 1 | cut -d, -f2,4)
    [ "${rate%%,*}" = 20 ] || fail "$c: expected 20 episodes, got $rate"
    cells+=" $(python3 -c 'import sys; print(f"{100 * float(sys.argv[1]):.0f}")' "${rate#*,}")"
  done
  run grep -E '^\| flat \(flat grid\) \|' out/table.md
  [ "$status" -eq 0 ] || fail "no flat row: $(cat out/table.md)"
  local got
  got=$(sed -E 's/\*\*//g; s/ \([0-9]+-[0-9]+\)//g; s/^\| flat \(flat grid\) \|//; s/ \|//g' <<< "$output")
  assert_equal "$got" "$cells"
  assert_equal "$(head -n 1 out/table.md)" "| controller (terrain) | clean | latency |"
  # The page: its block holds the table, the lines around it as they were.
  assert_equal "$(head -n 2 page.md)" "$(printf 'before\n<!-- robustness:t -->')"
  assert_equal "$(tail -n 2 page.md)" "$(printf '<!-- /robustness:t -->\nafter')"
  run diff <(sed -n '3,/^<!-- \/robustness:t -->/p' page.md | sed '$d') out/table.md
  [ "$status" -eq 0 ] || fail "block differs from the table: $output"
}

@test "robustness.sh: a candidate folder without a controller's file leaves its row out, with a line" {
  mkdir cand
  cp "$ROOT/share/policies/flat.policy" cand/
  EXPERTS=flat CLIMBER=1 COURSE_ROWS="student mixture" CONDITIONS=clean PER_TILE=1 THREADS=1 POLICY_DIR=cand \
    DOC=none.md run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  [[ "$stderr" == *"robustness: student: not in $PWD/cand, left out"* ]] || fail "$stderr"
  [[ "$stderr" == *"robustness: mixture: not in $PWD/cand, left out"* ]] || fail "$stderr"
  [ ! -e out/student-clean.rollout ] && [ ! -e out/mixture-clean.rollout ] && [ ! -e out/climber-clean.rollout ]
  run cut -d'|' -f2 out/table.md
  assert_equal "$(sed -n 3p <<< "$output")" " flat (flat grid) "
  [ "$(grep -c '^|' out/table.md)" -eq 3 ] || fail "expected the header, the rule and one row: $(cat out/table.md)"
}

@test "robustness.sh LEVELS: another robot's policies on grids of its own difficulty table, and the mixture-refit row left out without its experts" {
  EXPERTS=stairs-up CLIMBER=0 COURSE_ROWS=mixture-refit CONDITIONS=clean PER_TILE=1 THREADS=1 \
    POLICY_DIR="$ROOT/share/policies/go2w" LEVELS="$ROOT/share/terrains/go2w-levels.csv" DOC=none.md \
    run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  # The grid is terrain-gen's of that table, byte for byte, and not the default table's.
  terrain-gen --type stairs --direction up --levels "$ROOT/share/terrains/go2w-levels.csv" --rows 10 --cols 2 \
    --seed 6101 -o want.mp
  cmp out/grid-stairs-up.mp want.mp
  terrain-gen --type stairs --direction up --rows 10 --cols 2 --seed 6101 -o wheely.mp
  ! cmp -s out/grid-stairs-up.mp wheely.mp || fail "LEVELS did not change the grid"
  [ "$(metrics success out/stairs-up-clean.rollout --by controller -f csv | tail -n 1 | cut -d, -f2)" = 20 ]
  [[ "$stderr" == *"robustness: mixture-refit: not in $ROOT/share/policies/go2w, left out"* ]] || fail "$stderr"
  [ "$(grep -c '^|' out/table.md)" -eq 3 ] || fail "expected the header, the rule and one row: $(cat out/table.md)"
}

@test "robustness.sh: an unknown controller, condition or stage is refused in one line, exit 2" {
  COURSE_ROWS="student gaet" run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 2 ] || fail "exit $status"
  assert_equal "$stderr" "robustness.sh: COURSE_ROWS: unknown controller 'gaet' (expected student, generalist, gate, mixture, mixture-refit)"
  CONDITIONS="clean wind" run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 2 ] || fail "exit $status"
  assert_equal "$stderr" "robustness.sh: unknown condition 'wind'"
  STAGE=plot run --separate-stderr "$ROOT/scripts/robustness.sh" "$BUILD" out
  [ "$status" -eq 2 ] || fail "exit $status"
  assert_equal "$stderr" "robustness.sh: STAGE must be eval, docs or all, got 'plot'"
}
