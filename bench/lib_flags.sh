#!/usr/bin/env bash
# Prints the compiler flags a CMake build used for the library (its -march decides Eigen's alignment, so a
# benchmark linked against libwheely.a must be compiled with exactly these). Usage: bench/lib_flags.sh BUILD_DIR
set -euo pipefail
python3 - "${1:?build dir}/compile_commands.json" <<'PY'
import json, shlex, sys
for e in json.load(open(sys.argv[1])):
    if e["file"].endswith("lib/sim/world.cpp"):
        args = shlex.split(e["command"])[1:]
        keep, skip = [], False
        for a in args:
            if skip: skip = False; continue
            if a in ("-o", "-c"): skip = True; continue
            if a.endswith(".cpp"): continue
            keep.append(a)
        print(" ".join(shlex.quote(a) for a in keep))
        break
PY
