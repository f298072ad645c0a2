#!/usr/bin/env bats
# The documents state what the tree is: no words of the process that wrote them and no paths of the machine they
# were written on, in docs/, README.md, the man pages and share/policies/*.md; the reference pages undated and in
# the present tense; RESULTS.md's generated blocks undated;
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

# The reference pages alone: the pages less the dated history (docs/CHANGELOG.md) and what was tried
# (docs/experiments/).
reference_hits() {
  pages | grep -v -e '/docs/CHANGELOG\.md$' -e '/docs/experiments/' | sort | xargs grep -nHiE -- "$1" |
    sed "s|^$ROOT/||" || true
}

@test "the reference pages carry no dates: the dated history is docs/CHANGELOG.md's and docs/experiments/'" {
  found=$(reference_hits '\b20[0-9]{2}-(0[1-9]|1[0-2])-[0-3][0-9]\b')
  [ -z "$found" ] || fail "$(printf 'dates in the reference pages:\n%s' "$found")"
}

@test "the reference pages state the present: no words that tell how they came to be" {
  found=$(reference_hits '\b(used to|previously|no longer|formerly|at first|so far|until now|not yet|recently|yesterday|this week)\b')
  [ -z "$found" ] || fail "$(printf 'words of history in the reference pages:\n%s' "$found")"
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

@test "no shipped file under share/ holds an absolute path in its args" {
  files=$(find "$ROOT/share" -type f \( -name '*.policy' -o -name '*.gate' -o -name '*.selector' -o -name '*.trainlog' \
    -o -name '*.jsonl' \) | sort)
  [ -n "$files" ] || fail "no shipped policy, gate, selector or log found"
  # shellcheck disable=SC2086
  run "$ROOT/scripts/relative-args.py" check $files
  [ "$status" -eq 0 ] || fail "$(printf 'absolute paths in the args of shipped files:\n%s' "$output")"
}

@test "scripts/relative-args.py rewrites the args alone: a header's absolute path made relative, every other byte kept" {
  enter_run_dir
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 --levels "$ROOT/share/terrains/levels.csv" -o t.mp
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 --levels "$ROOT/share/terrains/levels.csv" --json -o t.jsonl
  cp t.mp before.mp
  cp t.jsonl before.jsonl
  run "$ROOT/scripts/relative-args.py" check t.mp t.jsonl
  [ "$status" -eq 1 ] && [ "${#lines[@]}" -eq 2 ] || fail "check: $status: $output"
  assert_line "t.mp: args.levels: $ROOT/share/terrains/levels.csv"
  run "$ROOT/scripts/relative-args.py" rewrite --map "/no/such/tree/=" t.mp
  [ "$status" -eq 1 ] && cmp t.mp before.mp || fail "a map that matches nothing: $status: $output"
  "$ROOT/scripts/relative-args.py" rewrite --map "$ROOT/=" t.mp t.jsonl
  "$ROOT/scripts/relative-args.py" check t.mp t.jsonl
  [ "$(jq -r '.args.levels' < <(head -n 1 t.jsonl))" = share/terrains/levels.csv ]
  # The records are the bytes they were (the stream after its header; the lines after the first).
  cmp <(tail -n +2 t.jsonl) <(tail -n +2 before.jsonl)
  /usr/bin/python3 - before.mp t.mp <<'PY'
import sys, msgpack
old, new = (list(msgpack.Unpacker(open(p, "rb"), raw=False)) for p in sys.argv[1:])
assert old[1:] == new[1:], "records changed"
assert list(old[0]) == list(new[0]) and all(old[0][k] == new[0][k] for k in old[0] if k != "args"), "header changed"
assert new[0]["args"] == dict(old[0]["args"], levels="share/terrains/levels.csv"), new[0]["args"]
PY
}

@test "scripts/relative-args.py: a NAME=PATH value (--expert, --gate-expert) is found and rewritten by its path" {
  enter_run_dir
  terrain-gen --type flat --rows 1 --cols 1 --tile-size 3 -o t.mp
  moe-run --oracle --expert "flat=$ROOT/share/policies/flat.policy" --terrain t.mp --episode-length 0.1 \
    --summary-only -o m.mp
  run "$ROOT/scripts/relative-args.py" check m.mp
  [ "$status" -eq 1 ] || fail "check: $status: $output"
  assert_output "m.mp: args.expert: flat=$ROOT/share/policies/flat.policy"
  "$ROOT/scripts/relative-args.py" rewrite --map "$ROOT/=" m.mp
  "$ROOT/scripts/relative-args.py" check m.mp
  /usr/bin/python3 - m.mp <<'PY'
import sys, msgpack
header = next(iter(msgpack.Unpacker(open(sys.argv[1], "rb"), raw=False)))
assert header["args"]["expert"] == ["flat=share/policies/flat.policy"], header["args"]["expert"]
PY
}
