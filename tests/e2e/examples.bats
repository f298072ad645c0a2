#!/usr/bin/env bats
# Every example runs as written, as Rust's doctests do: each block of a man page's EXAMPLES section (.nf/.fi) and
# each ```sh block of README.md, extracted by examples.py (which also checks that groff renders a man page's block
# as extracted, so what a reader copies is what runs). A document's blocks run in order, one bash each, in one
# scratch directory holding the shipped files a reader has at hand: share/ (the source tree's) and the shipped
# policies and selector under their own names (flat.policy, ..., terrain.selector). A block passes when every
# command in it exits 0 (a pipeline's writer that the reader closed early, as `| head -n 2` does, may die of
# SIGPIPE) and every output file it names (-o, --preview, --plot, --checkpoint, --export, ppo-train's -l, chromium's
# --screenshot=) exists and is not empty.
#
# Long examples are shortened by marked substitutions, so that the pages show the command a reader would type:
# a marker just before a block (a roff comment after the previous block, `.\" example-test: FROM => TO`; in
# Markdown an HTML comment on the lines just above the fence, `<!-- example-test: FROM => TO -->`) runs the block
# with every FROM replaced by TO, and fails if FROM is not in it. `example-test: needs CMD` skips a block where
# CMD is not installed (`needs mujoco-engine`: where the build has no MuJoCo engine); `example-test: skip: REASON`
# never runs it (README's `make test`, which runs this file).

load test_helper

setup() {
  enter_run_dir
  ln -s "$ROOT/share" share
  cp "$ROOT"/share/policies/*.policy "$ROOT"/share/policies/*.selector .
  # mpirun refuses root unless told (CI and the development machines run as root), and a small machine's slots.
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
}

# What runs before each block: stop at the first command that fails, naming its line in the block; a pipeline
# passes when its last command succeeds and the others succeed or die of SIGPIPE (141).
# shellcheck disable=SC2016  # the prelude's expansions are for the bash that runs it
PRELUDE='set -E -o pipefail
example_failed() {
  local line=$1 st=("${@:2}") ok=1 i
  for ((i = 0; i < ${#st[@]} - 1; i++)); do [ "${st[i]}" = 0 ] || [ "${st[i]}" = 141 ] || ok=0; done
  [ "${st[-1]}" = 0 ] && [ $ok = 1 ] || { echo "example line $((line - 7)): exit status ${st[*]}" >&2; exit 1; }
}
trap '\''example_failed $LINENO "${PIPESTATUS[@]}"'\'' ERR
'

# Whether this build has the MuJoCo engine (an optional part): a block marked `needs mujoco-engine` runs only then.
have_mujoco_engine() {
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o "$BATS_TEST_TMPDIR/engine-probe.mp" &&
    ! rollout --controller bezier --terrain "$BATS_TEST_TMPDIR/engine-probe.mp" --episode-length 0.02 --engine mujoco \
      -o /dev/null 2>&1 | grep -q "this build has no MuJoCo"
}

# run_examples DOC: runs DOC's example blocks (DOC relative to the source tree, or absolute) in the current
# directory. Each failure returns as well as failing, so that it fails under `run` too (no errexit there).
run_examples() {
  local doc=$1 path=$1 blocks="$BATS_TEST_TMPDIR/blocks" b
  [[ "$path" == /* ]] || path="$ROOT/$doc"
  rm -rf "$blocks"
  run python3 "$BATS_TEST_DIRNAME/examples.py" "$path" "$blocks"
  [ "$status" -eq 0 ] || { fail "examples.py $doc: $output"; return 1; }
  for b in "$blocks"/*; do
    local where cmd out missing=""
    where="example ${b##*/} ($(sed "s|^$ROOT/||" "$b/where"))"
    if [ -f "$b/skip" ]; then
      echo "# $where: not run: $(cat "$b/skip")" >&3
      continue
    fi
    while read -r cmd; do
      if [ "$cmd" = mujoco-engine ]; then have_mujoco_engine || missing="$missing $cmd"
      else command -v "$cmd" > /dev/null || missing="$missing $cmd"; fi
    done < "$b/needs"
    if [ -n "$missing" ]; then
      echo "# $where: not run, not installed:$missing" >&3
      continue
    fi
    { printf '%s' "$PRELUDE"; cat "$b/script"; } > "$b/run.sh"
    run timeout 300 bash "$b/run.sh"
    [ "$status" -eq 0 ] || {
      fail "$where failed (exit $status):
$(cat "$b/script")
--- its output, last 30 lines:
$(tail -n 30 <<< "$output")"
      return 1
    }
    while read -r out; do
      local files=() f
      mapfile -t files < <(compgen -G "$out")
      [ "${#files[@]}" -gt 0 ] || { fail "$where: it names $out, which it did not write"; return 1; }
      for f in "${files[@]}"; do
        [ -s "$f" ] || { fail "$where: it names $f, which it left empty"; return 1; }
      done
    done < "$b/outputs"
  done
}

@test "terrain-gen(1): every example runs" {
  run_examples man/man1/terrain-gen.1
}

@test "wheely-sim(1): every example runs" {
  run_examples man/man1/wheely-sim.1
}

@test "ppo-train(1): every example runs" {
  run_examples man/man1/ppo-train.1
}

@test "rollout(1): every example runs" {
  run_examples man/man1/rollout.1
}

@test "selector-fit(1): every example runs" {
  run_examples man/man1/selector-fit.1
}

@test "moe-run(1): every example runs" {
  run_examples man/man1/moe-run.1
}

@test "metrics(1): every example runs" {
  run_examples man/man1/metrics.1
}

@test "README.md: every example runs" {
  run_examples README.md
}

@test "every man page's examples are run here" {
  for page in "$ROOT"/man/man1/*.1; do
    grep -q "^  run_examples man/man1/${page##*/}\$" "$BATS_TEST_FILENAME" || fail "no test runs the examples of $page"
  done
}

# The test itself, on examples written here: it must fail where an example does.
write_doc() {
  printf '%s\n' "$@" > "$BATS_TEST_TMPDIR/doc.md"
}

@test "the examples test passes a writer that head cut off, applies its substitutions, fails a failing command" {
  write_doc '<!-- example-test: --cols 2 => --cols 1 -->' '```sh' 'yes | head -n 1' \
    'terrain-gen --type flat --rows 1 --cols 2 --json > t.jsonl' '```'
  run_examples "$BATS_TEST_TMPDIR/doc.md"
  [ "$(head -n 1 t.jsonl | jq .cols)" = 1 ] || fail "the substitution was not applied: $(head -n 1 t.jsonl)"
  write_doc '```sh' 'false' 'true' '```'
  run run_examples "$BATS_TEST_TMPDIR/doc.md"
  [ "$status" -ne 0 ] && [[ "$output" == *"example line 1: exit status 1"* ]] || fail "a failing command passed: $output"
  write_doc '```sh' 'terrain-gen --no-such-flag | cat' '```'
  run run_examples "$BATS_TEST_TMPDIR/doc.md"
  [ "$status" -ne 0 ] || fail "a failing writer in a pipeline passed"
}

@test "the examples test fails where a named output is missing or a substitution matches nothing" {
  write_doc '```sh' 'terrain-gen --type flat --rows 1 --cols 1 -o t.mp; rm t.mp' '```'
  run run_examples "$BATS_TEST_TMPDIR/doc.md"
  [ "$status" -ne 0 ] && [[ "$output" == *"it names t.mp, which it did not write"* ]] || fail "$output"
  write_doc '<!-- example-test: --cols 9 => --cols 1 -->' '```sh' 'terrain-gen --type flat --rows 1 --cols 2 -o t.mp' '```'
  run run_examples "$BATS_TEST_TMPDIR/doc.md"
  [ "$status" -ne 0 ] && [[ "$output" == *"substitution '--cols 9' matches nothing"* ]] || fail "$output"
}
