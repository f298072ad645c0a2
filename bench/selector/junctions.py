#!/usr/bin/env python3
"""Failures by junction on courses.sh's courses: for each controller and course, where its failed episodes ended, by
`metrics failures` (within 1.5 m either side of a junction from kind A into kind B, else on a kind or a strip: the rule
docs/RESULTS.md's tables use). Usage: junctions.py OUT_DIR (courses.sh's OUT_DIR: courseN.mp and its runs
courseN-CONTROLLER.mp; metrics on PATH)."""
import collections, csv, glob, io, os, re, subprocess, sys
out = sys.argv[1]


def metrics(*args):
    text = subprocess.run(["metrics", *args, "-f", "csv"], check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(text)))


runs = collections.defaultdict(list)  # controller -> [(course number, run file)]
for path in sorted(glob.glob(os.path.join(out, "course*-*.mp"))):
    m = re.match(r"course(\d+)-(.+)\.mp$", os.path.basename(path))
    runs[m.group(2)].append((int(m.group(1)), path))
for controller, files in runs.items():
    tally, n = collections.Counter(), 0
    for c, path in files:
        n += int(metrics("success", path, "--by", "controller")[0]["episodes"])
        for r in metrics("failures", "-t", os.path.join(out, f"course{c}.mp"), path):
            place = r["place"].replace(">", " -> ")
            if r["where"] == "junction":
                tally[f"course{c} junction {place}"] += int(r["failures"])
            else:
                tally[f"course{c} on {place} ({r['falls']} falls, {r['timeouts']} timeouts)"] += int(r["failures"])
    print(f"== {controller}: {n} episodes, {sum(tally.values())} failed")
    for k, v in sorted(tally.items()):
        print(f"  {v:3d}  {k}")
