# What every e2e file shares (each starts with `load test_helper`): bats' assertions, the source tree's root,
# and a fresh working directory per test.

bats_require_minimum_version 1.5.0
load '/usr/lib/bats/bats-support/load'
load '/usr/lib/bats/bats-assert/load'

ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"

# The records of JSON Lines streams, one a line: every line but the headers and the end records (docs/formats.md).
records() {
  jq -c 'select((has("format") or has("end_of_stream")) | not)' "$@"
}

# Runs the test in its own empty directory, $BATS_TEST_TMPDIR/run, so files a test writes never meet another's.
enter_run_dir() {
  mkdir -p "$BATS_TEST_TMPDIR/run"
  cd "$BATS_TEST_TMPDIR/run"
}

# Runs the program with the given arguments and -o out.mp: it must exit with status $1 and print exactly one line
# on stderr naming the program, and leave no out.mp (moe.bats, gate.bats).
expect_error() {
  local want=$1 program=$2
  shift 2
  run --separate-stderr "$program" "$@" -o out.mp
  [ "$status" -eq "$want" ] || fail "$program $*: exit $status, expected $want (stderr: $stderr)"
  [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$program $*: expected one line on stderr, got: $stderr"
  [[ "$stderr" == "$program":* ]] || fail "$program $*: message does not name the program: $stderr"
  [ ! -e out.mp ] || fail "$program $*: left out.mp behind"
}
