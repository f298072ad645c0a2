#!/usr/bin/env bats
# The documents state what the tree is: no words of the process that wrote them and no paths of the machine they
# were written on, in docs/, README.md, the man pages and share/policies/*.md; RESULTS.md's generated blocks undated;
# scripts/ standing without bench/; lib/'s stages standing without the programs' drivers (lib/app).

load test_helper

# The pages a user reads.
pages() {
  find "$ROOT/docs" -name '*.md'
  echo "$ROOT/README.md"
  find "$ROOT/man" -name '*.[1-9]'
  find "$ROOT/share/policies" -name '*.md'
}

# grep -n over the pages for an extended regular expression (case-insensitive); prints the hits, path from ROOT.
hits() {
  pages | sort | xargs grep -nHiE -- "$1" | sed "s|^$ROOT/||" || true
}

@test "the pages name no work process: sessions, work periods, leads, engineers, helpers, issues" {
  found=$(hits '\bsessions?\b|\bwork periods?\b|\bthis period\b|\blead.s\b|\bbuild-lead\b|\bengineers?\b|\bhelpers?\b|\bissues?\b|(^|[^&[:alnum:]])#[0-9]+\b')
  [ -z "$found" ] || fail "$(printf 'words of the process in the pages:\n%s' "$found")"
}

@test "the pages hold no absolute path of a machine's home, run or scratch folders" {
  found=$(hits '(^|[^[:alnum:]._-])/(work|home|tmp|root|Users|mnt|scratch|data)/')
  [ -z "$found" ] || fail "$(printf 'absolute machine paths in the pages:\n%s' "$found")"
}

@test "docs/RESULTS.md's generated blocks carry no dates" {
  found=$(awk '/<!-- results:/ { on = 1 } /<!-- \/results:/ { on = 0 } on && /20[0-9][0-9]-[01][0-9]-[0-3][0-9]/ { print FILENAME ":" FNR ": " $0 }' \
    "$ROOT/docs/RESULTS.md")
  [ -z "$found" ] || fail "$(printf 'dates in generated blocks:\n%s' "$found")"
  run grep -nE 'strftime|datetime|date -u|time\.(gmtime|localtime|ctime)' "$ROOT/scripts/results_docs.py"
  [ "$status" -eq 1 ] || fail "scripts/results_docs.py reads the clock: $output"
}

@test "scripts/ stands without bench/: no script sources or runs a file under bench/" {
  # Comments may name bench/ (what uses a script); code may not.
  run grep -rnE '^[^#]*(^|[^[:alnum:]_.-])bench/' "$ROOT/scripts"
  [ "$status" -eq 1 ] || fail "scripts/ runs or sources files under bench/: $output"
}

@test "the seven kinds are listed once, in scripts/kinds.sh, for every script" {
  run grep -rlE 'flat[ ,"]+stairs-up[ ,"]+stairs-down[ ,"]+slope-up' "$ROOT/scripts" "$ROOT/bench"
  [ "$output" = "$ROOT/scripts/kinds.sh" ] || fail "the kinds listed in: $output"
}

@test "lib/app holds the programs' drivers: no other folder of lib/ includes it, and only it includes CLI11" {
  found=$(grep -rlE '#include "app/' "$ROOT/lib" | grep -v "^$ROOT/lib/app/" | sed "s|^$ROOT/||" || true)
  [ -z "$found" ] || fail "$(printf 'lib/ files outside lib/app that include it:\n%s' "$found")"
  found=$(grep -rl '#include <CLI/' "$ROOT/lib" | grep -v "^$ROOT/lib/app/" | sed "s|^$ROOT/||" || true)
  [ -z "$found" ] || fail "$(printf 'lib/ files outside lib/app that include CLI11:\n%s' "$found")"
}
