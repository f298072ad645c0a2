#!/usr/bin/env bats
# Conventions every program follows: --help, --version, one-line usage errors, a lint-clean man page.

load test_helper

setup() {
  PROGRAMS=()
  for src in "$ROOT"/cmd/*.cpp; do PROGRAMS+=("$(basename "$src" .cpp)"); done
}

@test "there is at least one program" {
  [ "${#PROGRAMS[@]}" -ge 1 ]
}

@test "every program answers --help on stdout with exit 0" {
  for p in "${PROGRAMS[@]}"; do
    run --separate-stderr "$p" --help
    [ "$status" -eq 0 ] || fail "$p --help exited $status"
    [[ "$output" == *"Usage"* ]] || fail "$p --help printed no usage"
    [ -z "$stderr" ] || fail "$p --help wrote to stderr"
  done
}

@test "every program answers --version with its name and version, the commit and the build flags" {
  for p in "${PROGRAMS[@]}"; do
    run "$p" --version
    [ "$status" -eq 0 ] || fail "$p --version exited $status"
    [ "${#lines[@]}" -eq 3 ] || fail "$p --version printed '$output'"
    [[ "${lines[0]}" =~ ^$p\ [0-9]+\.[0-9]+\.[0-9]+$ ]] || fail "$p --version printed '${lines[0]}'"
    [[ "${lines[1]}" =~ ^commit\ ([0-9a-f]{12}(-dirty)?|unknown) ]] || fail "$p --version: no commit: '${lines[1]}'"
    [[ "${lines[2]}" == "built "*"-march="* ]] || fail "$p --version: no build flags: '${lines[2]}'"
  done
}

@test "a repeated option takes its last value, as GNU tools do" {
  run --separate-stderr terrain-gen --type stairs --type flat --rows 1 --rows 2 --cols 1 --json
  [ "$status" -eq 0 ] || fail "exit $status: $stderr"
  [ "$(head -n 1 <<< "$output" | jq -r '.rows, .type, .args.rows' | tr '\n' ' ')" = "2 flat 2 " ] ||
    fail "header: $(head -n 1 <<< "$output")"
}

@test "every man page documents WHEELY_SHARE" {
  for p in "${PROGRAMS[@]}"; do
    grep -q '^\.B WHEELY_SHARE' "$ROOT/man/man1/$p.1" || fail "$p.1 has no WHEELY_SHARE"
  done
}

@test "an unknown flag is a usage error: exit 2, one line on stderr, nothing on stdout" {
  for p in "${PROGRAMS[@]}"; do
    run --separate-stderr "$p" --no-such-flag
    [ "$status" -eq 2 ] || fail "$p --no-such-flag exited $status"
    [ -z "$output" ] || fail "$p wrote to stdout on a usage error"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "$p: expected one line, got: $stderr"
    [[ "$stderr" == "$p: "* ]] || fail "$p: message does not start with the program name: $stderr"
  done
}

@test "a --config file's key that is no option is a usage error naming the file and line, in every program" {
  # CLI11 ignored it: a misspelt gamma left the run at its default.
  printf '# settings\ngama = 0.9\n' > "$BATS_TEST_TMPDIR/bad.toml"
  local with_config=0
  for p in "${PROGRAMS[@]}"; do
    "$p" --help | grep -q -- '--config' || continue
    with_config=$((with_config + 1))
    run --separate-stderr "$p" --config "$BATS_TEST_TMPDIR/bad.toml"
    [ "$status" -eq 2 ] || fail "$p: exit $status, expected 2 (stderr: $stderr)"
    [ "$stderr" = "$p: $BATS_TEST_TMPDIR/bad.toml: line 2: unknown key 'gama' (see $p --help)" ] || fail "$p: $stderr"
  done
  [ "$with_config" -ge 6 ] || fail "only $with_config programs take --config"
  # The shipped configuration is all ppo-train's keys: the run gets as far as its terrain.
  run --separate-stderr ppo-train --config "$ROOT/share/configs/expert.toml" -t "$BATS_TEST_TMPDIR/none.mp" -o p.policy
  [ "$status" -eq 1 ] && [[ "$stderr" == *"none.mp"* ]] || fail "exit $status: $stderr"
}

@test "every program has a man page with the standard sections, and it lints clean" {
  for p in "${PROGRAMS[@]}"; do
    page="$ROOT/man/man1/$p.1"
    [ -f "$page" ] || fail "no man page for $p"
    for s in NAME SYNOPSIS DESCRIPTION OPTIONS EXAMPLES "EXIT STATUS" FILES "SEE ALSO"; do
      grep -q "^\.SH \"\?$s\"\?" "$page" || fail "$page lacks section $s"
    done
    run groff -man -ww -z "$page"
    [ "$status" -eq 0 ] && [ -z "$output" ] || fail "groff warnings for $page: $output"
  done
}

@test "every man page belongs to a program" {
  for page in "$ROOT"/man/man1/*.1; do
    [ -f "$ROOT/cmd/$(basename "$page" .1).cpp" ] || fail "$page has no program"
  done
}
