"""A course's segments, read from terrain-gen itself, and the one rule for where on a course an episode ended.

Imported by scripts/results_docs.py and the selector benchmark's junctions.py (terrain-gen on PATH). The course grammar
(terrain-gen(1) --course) is terrain-gen's alone: the segments come from the records `terrain-gen --course SPEC
--json` prints, never from parsing SPEC again."""
import functools
import json
import os
import subprocess

# An episode that ended within this distance of a junction, either side of it, ended at that junction.
JUNCTION_M = 1.5

# Segment lengths do not depend on the levels table; this one holds every level a course may name (1-20).
LEVELS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "share", "terrains", "extended.csv")


def kind(record):
    """A segment record's kind: flat, or TYPE-DIRECTION (stairs-up, ...)."""
    return record["type"] if record["type"] == "flat" else f"{record['type']}-{record['direction']}"


@functools.lru_cache(maxsize=None)
def segments(spec):
    """The course's segments along x from the course's start (the spawn strip's back edge): (start, end, kind),
    the spawn and end strips left out."""
    out = subprocess.run(["terrain-gen", "--course", spec, "--levels", LEVELS, "--json"], check=True,
                         capture_output=True, text=True).stdout.splitlines()
    records = [json.loads(line) for line in out[1:]]
    return tuple((r["min"][0], r["max"][0], kind(r)) for r in records if r.get("role") == "course")


def junction_place(spec, x):
    """Where a run on the course ended at x (from the course's start): 'A -> B' within JUNCTION_M of a junction
    from kind A into kind B (either side), else 'on KIND' (or the spawn or end strip)."""
    segs = segments(spec)
    junctions = [(segs[i][0], segs[i - 1][2], segs[i][2]) for i in range(1, len(segs))]
    near = min(junctions, key=lambda j: abs(x - j[0]), default=None)
    if near and abs(x - near[0]) <= JUNCTION_M:
        return f"{near[1]} -> {near[2]}"
    if x < segs[0][0]:
        return "on the spawn strip"
    if x >= segs[-1][1]:
        return "on the end strip"
    return "on " + next(k for a, b, k in segs if a <= x < b)
