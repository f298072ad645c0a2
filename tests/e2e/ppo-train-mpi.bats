#!/usr/bin/env bats
# Data-parallel ppo-train over MPI: every process holds the same parameters after every update, a run resumes
# exactly with the same process count and refuses another.

load test_helper

setup() {
  command -v mpirun > /dev/null || skip "Open MPI is not installed (make deps installs it)"
  ldd "$(command -v ppo-train)" | grep -q libmpi || skip "ppo-train was built without MPI"
  T="$BATS_TEST_TMPDIR"
  # CI and the development machines run as root, which mpirun refuses unless told.
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
  terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o "$T/flat.mp"
  terrain-gen --type stairs --direction down --rows 2 --cols 1 --tile-size 3 -o "$T/sd.mp"
  SMALL=(-t "$T/flat.mp" -t "$T/sd.mp" --num-envs 8 --steps-per-env 8 --hidden 32,32 --wheel-action-scale 5
         --episode-length 4 --threads 1 --seed 3)
}

log_values() {
  jq -c 'del(.samples_per_second, .time_physics, .time_inference, .time_learning, .time_total, .time_communication, .args)' "$1"
}

@test "mpirun -np 2: both processes hold identical parameters after every iteration, and it learns from both" {
  mpirun -np 2 ppo-train "${SMALL[@]}" -o "$T/p.policy" -l "$T/p.jsonl" --json -n 4
  [ "$(records "$T/p.jsonl" | wc -l)" -eq 4 ]
  # every record: two hashes, equal; and the parameters move from one iteration to the next
  [ "$(records "$T/p.jsonl" | jq -s '[.[] | (.param_hashes | length == 2 and .[0] == .[1])] | all')" = true ]
  [ "$(records "$T/p.jsonl" | jq -s '[.[].param_hashes[0]] | unique | length')" -eq 4 ]
  [ "$(records "$T/p.jsonl" | tail -n 1 | jq .processes)" -eq 2 ]
  # samples count both processes' robots: 8 robots x 8 steps x 4 iterations
  [ "$(records "$T/p.jsonl" | tail -n 1 | jq .samples)" -eq 256 ]
  [ -s "$T/p.policy" ]
}

@test "mpirun -np 2: a run resumes exactly with two processes and refuses one" {
  mpirun -np 2 ppo-train "${SMALL[@]}" -o "$T/full.policy" -l "$T/full.jsonl" --json -n 4
  mpirun -np 2 ppo-train "${SMALL[@]}" -o "$T/part.policy" -l "$T/part.jsonl" --json -n 2 --checkpoint "$T/ck"
  mpirun -np 2 ppo-train "${SMALL[@]}" -o "$T/part.policy" -l "$T/part.jsonl" --json -n 4 --checkpoint "$T/ck" --resume "$T/ck"
  diff <(log_values "$T/full.jsonl") <(log_values "$T/part.jsonl")
  run --separate-stderr ppo-train "${SMALL[@]}" -o "$T/x.policy" -n 4 --resume "$T/ck"
  [ "$status" -eq 1 ]
  [[ "$stderr" == *"made by 2"* ]]
}

@test "mpirun -np 2: robots that do not split evenly are a usage error" {
  run mpirun -np 2 ppo-train -t "$T/flat.mp" --num-envs 9 --wheel-action-scale 5 --threads 1 -o "$T/x.policy" -n 1
  [ "$status" -ne 0 ]
  [[ "$output" == *"divide evenly over the 2 processes"* ]]
  [ ! -e "$T/x.policy" ]
}

@test "mpirun -np 2: a privileged critic is refused, named" {
  run mpirun -np 2 ppo-train "${SMALL[@]}" --privileged-critic -o "$T/x.policy" -n 1
  [ "$status" -ne 0 ]
  [[ "$output" == *"privileged-critic: "*"one process"* ]]
  [ ! -e "$T/x.policy" ]
}
