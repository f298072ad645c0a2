#!/usr/bin/env bats
# make install and make uninstall, as a Debian or GNU package does them: programs, man pages, data, README,
# LICENSE and docs under share/doc; no package manager run; uninstall removes every file it installed.

load test_helper

setup() {
  BIN_DIR="$(dirname "$(command -v terrain-gen)")"
  BUILD="$(dirname "$BIN_DIR")"
  [ -f "$BUILD/CMakeCache.txt" ] || skip "no configured build directory beside the programs under test"
  DEST="$BATS_TEST_TMPDIR/root"
  # Package tools that must not run: each records its call and fails.
  mkdir -p "$BATS_TEST_TMPDIR/fake"
  for t in apt-get apt dpkg-query; do
    printf '#!/bin/sh\necho "%s $*" >> "%s/called"\nexit 1\n' "$t" "$BATS_TEST_TMPDIR" > "$BATS_TEST_TMPDIR/fake/$t"
    chmod +x "$BATS_TEST_TMPDIR/fake/$t"
  done
}

@test "make install puts programs, man pages, data and docs under PREFIX; make uninstall removes them" {
  PATH="$BATS_TEST_TMPDIR/fake:$PATH" run make -C "$ROOT" --no-print-directory install BUILD="$BUILD" \
    DESTDIR="$DEST" PREFIX=/usr
  assert_success
  [ ! -e "$BATS_TEST_TMPDIR/called" ] || fail "make install ran: $(cat "$BATS_TEST_TMPDIR/called")"
  for f in bin/terrain-gen bin/rollout share/man/man1/rollout.1 share/wheely/terrains/levels.csv \
           share/wheely/robots/wheely.urdf share/doc/wheely/README.md share/doc/wheely/LICENSE \
           share/doc/wheely/formats.md; do
    [ -f "$DEST/usr/$f" ] || fail "not installed: $f"
  done
  # The installed program finds its installed data.
  run "$DEST/usr/bin/terrain-gen" --type flat --rows 1 --cols 1 --json
  assert_success
  run make -C "$ROOT" --no-print-directory uninstall BUILD="$BUILD" DESTDIR="$DEST" PREFIX=/usr
  assert_success
  left=$(find "$DEST" -type f)
  [ -z "$left" ] || fail "left after uninstall: $left"
}
