#!/usr/bin/env bats
# Where -o, --preview and --plot write: regular files whole or not at all (mode kept), FIFOs, devices and
# process substitutions straight through, symbolic links followed, read-only files refused; nothing else
# damaged and no temporary file left behind, even after a signal or a full disk.

load test_helper

setup() {
  enter_run_dir
  TERRAIN=(terrain-gen --type flat --rows 1 --cols 1)
}

no_temporaries() {
  local left
  left=$(find . -name '*.tmp.*')
  [ -z "$left" ] || fail "temporary files left behind: $left"
}

@test "-o onto a FIFO writes through it and leaves the FIFO" {
  "${TERRAIN[@]}" -o expected.mp
  mkfifo pipe
  timeout 20 cat pipe > got.mp &
  run timeout 20 "${TERRAIN[@]}" -o pipe
  assert_success
  wait
  [ -p pipe ] || fail "the FIFO was replaced"
  cmp expected.mp got.mp
  no_temporaries
}

@test "-o /dev/null, /dev/stdout and a process substitution write through" {
  "${TERRAIN[@]}" -o expected.mp
  run "${TERRAIN[@]}" -o /dev/null
  assert_success
  [ -c /dev/null ] || fail "/dev/null is no longer a character device"
  "${TERRAIN[@]}" -o /dev/stdout | cat > stdout.mp
  cmp expected.mp stdout.mp
  run timeout 20 bash -c "${TERRAIN[*]} -o >(cat > procsub.mp); wait \$!"
  assert_success
  cmp expected.mp procsub.mp
  no_temporaries
}

@test "-o through a symbolic link writes its target and keeps the link" {
  echo old > target.mp
  ln -s target.mp link.mp
  run "${TERRAIN[@]}" -o link.mp
  assert_success
  [ -L link.mp ] || fail "the link was replaced by a file"
  "${TERRAIN[@]}" -o expected.mp
  cmp expected.mp target.mp
  no_temporaries
}

@test "-o onto an existing file keeps its mode; a read-only file is refused and kept" {
  echo old > out.mp
  chmod 600 out.mp
  run "${TERRAIN[@]}" -o out.mp
  assert_success
  [ "$(stat -c %a out.mp)" = 600 ] || fail "mode became $(stat -c %a out.mp)"
  echo old > ro.mp
  chmod 444 ro.mp
  run --separate-stderr "${TERRAIN[@]}" -o ro.mp
  [ "$status" -eq 1 ] || fail "exit $status writing over a read-only file"
  [[ "$stderr" == *"ro.mp: is read-only"* ]] || fail "stderr: $stderr"
  [ "$(cat ro.mp)" = old ] || fail "the read-only file was replaced"
  no_temporaries
}

@test "--preview onto a FIFO and a directory" {
  mkfifo preview
  timeout 20 cat preview > got.png &
  run timeout 20 "${TERRAIN[@]}" -o /dev/null --preview preview
  assert_success
  wait
  [ -p preview ] && [ -s got.png ] || fail "the preview did not go through the FIFO"
  mkdir dir.png
  run --separate-stderr "${TERRAIN[@]}" -o /dev/null --preview dir.png
  [ "$status" -eq 1 ] || fail "exit $status"
  [[ "$stderr" == *"dir.png: is a directory"* ]] || fail "stderr: $stderr"
  [ -d dir.png ]
  no_temporaries
}

@test "a signal leaves no temporary file and no output" {
  wheely-sim --duration 3600 -o out.mp &
  pid=$!
  # Wait until the output is being written, then stop the run.
  for _ in $(seq 100); do [ -n "$(find . -name 'out.mp.tmp.*' -size +1k)" ] && break; sleep 0.1; done
  kill -TERM "$pid"
  wait "$pid" || true
  [ ! -e out.mp ] || fail "a stopped run left out.mp"
  no_temporaries
}

@test "metrics: a failed write to stdout is an error" {
  run --separate-stderr metrics curve "$ROOT/share/policies/slope-down-train.trainlog"
  assert_success
  run --separate-stderr bash -c "metrics curve '$ROOT/share/policies/slope-down-train.trainlog' > /dev/full"
  [ "$status" -eq 1 ] || fail "exit $status writing to /dev/full"
  [[ "$stderr" == "metrics: <stdout>: write failed: No space left on device" ]] || fail "stderr: $stderr"
}

@test "metrics --plot on a full disk fails and keeps the old plot" {
  log="$ROOT/share/policies/slope-down-train.trainlog"
  metrics curve "$log" --plot curve.png > /dev/null
  cp curve.png old.png
  # A file size limit, with SIGXFSZ ignored, fails writes as a full disk does.
  run --separate-stderr bash -c "trap '' XFSZ; ulimit -f 8; metrics curve '$log' --plot curve.png > /dev/null"
  [ "$status" -eq 1 ] || fail "exit $status with the disk full"
  [[ "$stderr" == "metrics: curve.png: "* ]] || fail "stderr: $stderr"
  cmp old.png curve.png
  ln -s /dev/full full.png
  run --separate-stderr metrics curve "$log" --plot full.png
  [ "$status" -eq 1 ] || fail "exit $status plotting onto /dev/full"
  [ -L full.png ] || fail "the link to /dev/full was replaced"
  no_temporaries
}

@test "the same run written under other names gives the same bytes (timing fields of the log aside)" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp -n 1 --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --seed 5)
  ppo-train "${small[@]}" -o a.policy -l a.log --checkpoint a.ck
  ppo-train "${small[@]}" -o b.policy -l b.log --checkpoint b.ck
  cmp a.policy b.policy
  # msgpack floats have one size, so the log's length (the checkpoint's log_bytes) does not vary with the timings.
  cmp a.ck b.ck
  diff <(metrics curve -f csv -l run a.log) <(metrics curve -f csv -l run b.log)
}

@test "ppo-train -l: a run or a resume that fails leaves the old log as it was" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --seed 5)
  ppo-train "${small[@]}" -n 2 -o a.policy -l run.log --checkpoint a.ck --checkpoint-every 1 2> /dev/null
  cp run.log old.log
  # Each run trains its iterations, then cannot write its policy: not a success, so the log is not replaced.
  run --separate-stderr ppo-train "${small[@]}" -n 3 -o no/such/dir/p.policy -l run.log
  [ "$status" -eq 1 ] || fail "exit $status: $stderr"
  cmp old.log run.log
  run --separate-stderr ppo-train "${small[@]}" -n 3 -o no/such/dir/p.policy -l run.log --resume a.ck
  [ "$status" -eq 1 ] || fail "exit $status: $stderr"
  cmp old.log run.log
  # A resume refused before it trains (another seed) keeps it too.
  run --separate-stderr ppo-train "${small[@]}" --seed 6 -n 3 -o p.policy -l run.log --resume a.ck
  [ "$status" -eq 1 ] || fail "exit $status: $stderr"
  cmp old.log run.log
  no_temporaries
  # One that succeeds continues it: the old log's bytes up to its end record, then the third iteration.
  ppo-train "${small[@]}" -n 3 -o p.policy -l run.log --resume a.ck 2> /dev/null
  end=$(/usr/bin/python3 -c 'import msgpack; print(len(msgpack.packb({"end_of_stream": True, "records": 2})))')
  cmp -n "$(($(stat -c %s old.log) - end))" old.log run.log
  ! cmp -s -n "$(stat -c %s old.log)" old.log run.log || fail "the old end record was kept"
  [ "$(metrics curve -f csv run.log | tail -n +2 | wc -l)" -eq 3 ] || metrics curve -f csv run.log
  no_temporaries
}

@test "ppo-train -l: the log goes in place at the first checkpoint or the end, not before" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --seed 5 -n 1000000 -o p.policy -l run.log)
  echo old > run.log
  ppo-train "${small[@]}" --checkpoint-every 1000000 2> err &
  pid=$!
  for _ in $(seq 300); do [ "$(grep -c '^it ' err)" -ge 2 ] && break; sleep 0.1; done
  [ "$(cat run.log)" = old ] || fail "the old log was replaced before the first checkpoint"
  [ -n "$(find . -name 'run.log.tmp.*')" ] || fail "no temporary log while training"
  kill -TERM "$pid"
  code=0
  wait "$pid" || code=$?
  [ "$code" -eq 143 ] || fail "exit $code, expected 143"
  # Stopped by a signal, the run ends as a success does: the policy, then the log in place, every iteration.
  [ "$(metrics curve -f csv run.log | tail -n +2 | wc -l)" -eq "$(grep -c '^it ' err)" ]
  no_temporaries
  # Killed outright after its first checkpoint (iteration 2), the log is in place with what was done.
  ppo-train "${small[@]}" --checkpoint-every 2 2> err &
  pid=$!
  for _ in $(seq 300); do [ "$(grep -c '^it ' err)" -ge 4 ] && break; sleep 0.1; done
  kill -KILL "$pid"
  wait "$pid" || true
  [ "$(metrics curve -f csv run.log | tail -n +2 | wc -l)" -ge 2 ]
  # It has no end record: read to its last whole record, with a note (a cut rollout stream is an error).
  run --separate-stderr metrics curve -f csv run.log
  [ "$status" -eq 0 ] && [[ "$stderr" == "metrics: run.log: note: no end record after "*" records: "* ]] || \
    fail "exit $status: $stderr"
  no_temporaries
}

@test "ppo-train --checkpoint: a FIFO, a device, a directory or stdout is refused, not a hang" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp -n 2 --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --checkpoint-every 1 -o p.policy)
  mkfifo ck.fifo
  mkdir ck.dir
  # Its first checkpoint blocked in open(2) on a FIFO with no reader, and SIGTERM only asked the loop to stop.
  for ck in ck.fifo /dev/null ck.dir -; do
    run --separate-stderr timeout -k 5 30 ppo-train "${small[@]}" --checkpoint "$ck"
    [ "$status" -eq 2 ] || fail "--checkpoint '$ck': exit $status, expected 2 (stderr: $stderr)"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "--checkpoint '$ck': expected one line: $stderr"
    [[ "$stderr" == "ppo-train: --checkpoint: "*"expected a regular file"* ]] || fail "--checkpoint '$ck': $stderr"
    [ ! -e p.policy ] || fail "--checkpoint '$ck': wrote the policy"
  done
  [ -p ck.fifo ] && [ -d ck.dir ] && [ -c /dev/null ]
  no_temporaries
}

@test "ppo-train -o, -l onto a FIFO nobody reads: SIGTERM stops the run, saying so; --resume from one too" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp -n 1 --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1)
  mkfifo out.fifo log.fifo ck.fifo
  # The policy's open(2) on a FIFO with no reader was restarted after SIGTERM: only SIGKILL (137) ended the run.
  stopped() {
    run --separate-stderr timeout --preserve-status -k 5 -s TERM 3 ppo-train "${small[@]}" "$@"
    [ "$status" -eq 143 ] || fail "$*: exit $status, expected 143 (stopped by SIGTERM; stderr: $stderr)"
  }
  stopped -o out.fifo --checkpoint a.ck
  last=$(printf '%s\n' "$stderr" | tail -n 1)
  [ "$last" = "ppo-train: stopped by signal 15 at iteration 1, out.fifo: not written (no reader opened it), checkpoint written" ] ||
    fail "$stderr"
  [ -s a.ck ] && [ -p out.fifo ] || fail "no checkpoint, or the FIFO replaced"
  stopped -o p.policy -l log.fifo
  [ "$stderr" = "ppo-train: stopped by signal 15: log.fifo: not written (no reader opened it)" ] || fail "$stderr"
  # A reader that holds the FIFO open and reads nothing: the write of a policy larger than a pipe holds waited
  # for ever.
  sleep 10 < out.fifo &
  reader=$!
  stopped -o out.fifo --hidden 128,128
  kill "$reader"
  last=$(printf '%s\n' "$stderr" | tail -n 1)
  [ "$last" = "ppo-train: stopped by signal 15 at iteration 1, out.fifo: not written whole (its reader took nothing for a second)" ] ||
    fail "$stderr"
  [ ! -e p.policy ]
  # A checkpoint FIFO with no writer: the run ends on the signal before it trains.
  stopped -o p.policy --resume ck.fifo
  [ ! -e p.policy ]
  no_temporaries
}

@test "ppo-train --resume: a log that is not the run's own up to its checkpoint is refused and kept" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --seed 5)
  ppo-train "${small[@]}" -n 2 -o a.policy -l run.log --checkpoint a.ck --checkpoint-every 1 2> /dev/null
  ppo-train "${small[@]}" -n 3 -o b.policy -l longer.log 2> /dev/null
  ppo-train "${small[@]}" -n 2 -o c.policy -l run.jsonl --json --checkpoint c.ck 2> /dev/null
  ppo-train "${small[@]}" -n 2 -o d.policy --checkpoint nolog.ck 2> /dev/null
  # Each resume copied the log's first bytes without a look and ended 0 with a log no reader could read.
  size=$(stat -c %s run.log)
  { head -c $((size - 50)) run.log; head -c 50 /dev/zero | tr '\0' '\301'; } > corrupt.log
  { cat flat.mp; head -c "$size" /dev/zero; } > terrain.log
  expect_refused() {
    local log=$1 what=$2 want=$3
    shift 3
    cp "$log" before
    run --separate-stderr ppo-train "${small[@]}" -n 3 -o p.policy -l "$log" "$@"
    [ "$status" -eq "$want" ] || fail "-l $log $*: exit $status, expected $want (stderr: $stderr)"
    [ "$(printf '%s\n' "$stderr" | wc -l)" -eq 1 ] || fail "-l $log: expected one line: $stderr"
    [[ "$stderr" == "ppo-train: "*"$what"* ]] || fail "-l $log: message lacks '$what': $stderr"
    cmp before "$log" || fail "-l $log: the log was changed"
    [ ! -e p.policy ] || fail "-l $log: wrote a policy"
  }
  expect_refused corrupt.log "corrupt.log: byte " 1 --resume a.ck
  expect_refused terrain.log "terrain.log: byte 0: format is 'wheely.terrain', expected 'wheely.trainlog'" 1 --resume a.ck
  expect_refused longer.log "longer.log: byte " 1 --resume a.ck
  expect_refused run.jsonl "run.jsonl: JSON Lines, and this run writes msgpack" 1 --resume c.ck
  expect_refused run.log "run.log: not JSON Lines, and this run writes them (--json)" 1 --resume a.ck --json
  expect_refused run.log "--log 'run.log': the run being resumed wrote no log" 2 --resume nolog.ck
  # Shaped as the run's log and not its bytes (each was copied into the new log, exit 0): a float inside the
  # checkpoint's last record (its learning rate), the header's seed, a key of the header's args.
  /usr/bin/python3 - a.ck <<'PY'
import msgpack, sys
size = msgpack.unpackb(open(sys.argv[1], 'rb').read(), raw=False)['log_bytes']
log = open('run.log', 'rb').read()
at = log.rindex(b'\xadlearning_rate\xcb', 0, size) + 22  # the float64's last byte
for name, changed in [('float.log', log[:at] + bytes([log[at] ^ 1]) + log[at + 1:]),
                      ('seed.log', log.replace(b'\xa4seed\xa15', b'\xa4seed\xa16', 1)),
                      ('key.log', log.replace(b'\xa4seed', b'\xa4sEed', 1))]:
    assert changed != log and len(changed) == len(log)
    open(name, 'wb').write(changed)
PY
  for log in float.log seed.log key.log; do
    expect_refused "$log" "$log: not this run's log up to its checkpoint (the checksum of its header and first 2 records" \
      1 --resume a.ck
  done
  no_temporaries
  # The run's own log resumes, in either form.
  ppo-train "${small[@]}" -n 3 -o p.policy -l run.log --resume a.ck 2> /dev/null
  ppo-train "${small[@]}" -n 3 -o p.policy -l run.jsonl --json --resume c.ck 2> /dev/null
  [ "$(metrics curve -f csv run.log | tail -n +2 | wc -l)" -eq 3 ]
  [ "$(records run.jsonl | wc -l)" -eq 3 ]
}

@test "ppo-train -l on a full disk: exit 1 with one line, and the log in place whole to its last record" {
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.mp
  small=(-t flat.mp --num-envs 4 --steps-per-env 4 --hidden 8 --threads 1 --seed 5 -n 100 -o p.policy)
  # A file size limit of 8 KiB stands in for a full disk: the log is put in place at iteration 1 (every
  # iteration is a checkpoint), and a later record is cut short where the limit falls.
  run --separate-stderr bash -c 'trap "" XFSZ; ulimit -f 8; exec ppo-train "$@" -l run.log --checkpoint-every 1' _ "${small[@]}"
  [ "$status" -eq 1 ] || fail "exit $status, expected 1 (stderr: $stderr)"
  [[ "$stderr" == *"ppo-train: run.log: write failed: File too large" ]] || fail "$stderr"
  [ "$(printf '%s\n' "$stderr" | grep -vc '^it \|robots on')" -eq 1 ] || fail "expected one error line: $stderr"
  # Half a last record made the whole log unreadable.
  records=$(metrics curve -f csv run.log | tail -n +2 | wc -l)
  [ "$records" -ge 1 ] && [ "$records" -eq "$(printf '%s\n' "$stderr" | grep -c '^it ')" ] || \
    fail "$records records for $(printf '%s\n' "$stderr" | grep -c '^it ') iterations"
  [ ! -e p.policy ]
  no_temporaries
  # A device that is full fails the same way, at once.
  run --separate-stderr ppo-train "${small[@]}" -l /dev/full
  [ "$status" -eq 1 ] && [ "$stderr" = "ppo-train: /dev/full: write failed: No space left on device" ] || \
    fail "exit $status: $stderr"
}
