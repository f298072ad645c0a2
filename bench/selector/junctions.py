#!/usr/bin/env python3
"""Failures by junction on courses.sh's courses: for each failed episode, the junction (kind A into kind B) the base
ended within 1.5 m of, else the kind it ended on. Usage: junctions.py OUT_DIR (with OUT_DIR/ep-CONTROLLER-N.jsonl,
the episode records of moe-run --summary-only --json on courses.sh's course N)."""
import collections, glob, json, os, re, subprocess, sys

out = sys.argv[1]
# courses.sh's courses and terrain seeds (20, 21, 22)
COURSES = ["flat@2,stairs-up:5,flat@2,slope-up:6@6,stairs-down:4",
           "flat@2,slope-up:4@5,stairs-down:5,flat@2,stairs-up:6",
           "flat@2,rough-down:5@6,flat@2,stairs-up:4,stairs-down:4"]


def kind(r):
    return r["type"] if r["type"] == "flat" else r["type"] + "-" + r["direction"]


runs = collections.defaultdict(list)
for path in sorted(glob.glob(os.path.join(out, "ep-*-*.jsonl"))):
    m = re.match(r"ep-(.+)-(\d+)\.jsonl$", os.path.basename(path))
    runs[m.group(1)].append((int(m.group(2)), path))
for controller, files in runs.items():
    tally, n = collections.Counter(), 0
    for c, path in files:
        lines = subprocess.run(["terrain-gen", "--course", COURSES[c - 1], "--seed", str(19 + c), "--json"],
                               capture_output=True, text=True, check=True).stdout.splitlines()
        segments = [json.loads(l) for l in lines[1:]]
        bounds = [(s["min"][0], kind(segments[k - 1]), kind(s)) for k, s in enumerate(segments)
                  if k > 0 and kind(segments[k - 1]) != kind(s)]
        for line in open(path):
            e = json.loads(line)
            if e.get("kind") != "episode":
                continue
            n += 1
            if e["success"]:
                continue
            x = e["final_pos"][0]
            near = [b for b in bounds if abs(x - b[0]) <= 1.5]
            if near:
                tally[f"course{c} junction {near[0][1]} -> {near[0][2]}"] += 1
            else:
                seg = next((s for s in segments if s["min"][0] <= x <= s["max"][0]), segments[-1])
                tally[f"course{c} on {kind(seg)} ({e['end']})"] += 1
    print(f"== {controller}: {n} episodes, {sum(tally.values())} failed")
    for k, v in sorted(tally.items()):
        print(f"  {v:3d}  {k}")
