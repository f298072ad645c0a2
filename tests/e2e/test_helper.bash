# What every e2e file shares (each starts with `load test_helper`): bats' assertions, the source tree's root,
# and a fresh working directory per test.

bats_require_minimum_version 1.5.0
load '/usr/lib/bats/bats-support/load'
load '/usr/lib/bats/bats-assert/load'

ROOT="$(cd "$BATS_TEST_DIRNAME/../.." && pwd)"

# Runs the test in its own empty directory, $BATS_TEST_TMPDIR/run, so files a test writes never meet another's.
enter_run_dir() {
  mkdir -p "$BATS_TEST_TMPDIR/run"
  cd "$BATS_TEST_TMPDIR/run"
}
