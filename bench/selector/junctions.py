#!/usr/bin/env python3
"""Failures by junction on courses.sh's courses: for each failed episode, the junction (kind A into kind B) it ended
near, else the kind it ended on, by scripts/courses.py's rule (JUNCTION_M either side of a junction, the rule
docs/RESULTS.md's tables use). Usage: junctions.py OUT_DIR (with OUT_DIR/ep-CONTROLLER-N.jsonl, the episode records
of moe-run --summary-only --json on courses.sh's course N; terrain-gen on PATH)."""
import collections, glob, json, os, re, subprocess, sys
SCRIPTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
from courses import junction_place  # noqa: E402  scripts/courses.py
out = sys.argv[1]
# courses.sh's courses (scripts/kinds.sh's SELECTOR_COURSES; terrain seeds 20, 21, 22)
COURSES = subprocess.run(["bash", "-c", '. "$0/kinds.sh" && printf "%s\\n" "${SELECTOR_COURSES[@]}"', SCRIPTS],
                         check=True, capture_output=True, text=True).stdout.splitlines()
runs = collections.defaultdict(list)
for path in sorted(glob.glob(os.path.join(out, "ep-*-*.jsonl"))):
    m = re.match(r"ep-(.+)-(\d+)\.jsonl$", os.path.basename(path))
    runs[m.group(1)].append((int(m.group(2)), path))
for controller, files in runs.items():
    tally, n = collections.Counter(), 0
    for c, path in files:
        for line in open(path):
            e = json.loads(line)
            if e.get("kind") != "episode":
                continue
            n += 1
            if e["success"]:
                continue
            place = junction_place(COURSES[c - 1], e["final_pos"][0])
            tally[f"course{c} junction {place}" if "->" in place else f"course{c} {place} ({e['end']})"] += 1
    print(f"== {controller}: {n} episodes, {sum(tally.values())} failed")
    for k, v in sorted(tally.items()):
        print(f"  {v:3d}  {k}")
