#!/usr/bin/python3
"""Recomputes the demo's results table (results.csv) from the records it names (results-records.csv: controller, file in DEMO_OUT_DIR), reading the
msgpack streams directly (Debian python3-msgpack), not through metrics: exit 0 when every figure matches, else 1
with one line per mismatch. Usage: check_demo_table.py DEMO_OUT_DIR"""
import csv
import math
import os
import sys

import msgpack


def records(path):
    """The records of a wheely.rollout stream, after its header and up to its end record (which must count them)."""
    with open(path, "rb") as f:
        unpacker = msgpack.Unpacker(f, raw=False, strict_map_key=False)
        header = next(unpacker)
        assert header["format"] == "wheely.rollout", f"{path}: not a wheely.rollout stream"
        n = 0
        for r in unpacker:
            if "end_of_stream" in r:
                assert r == {"end_of_stream": True, "records": n}, f"{path}: end record {r} after {n} records"
                assert unpacker.tell() == os.path.getsize(path), f"{path}: bytes after the end record"
                return
            n += 1
            yield r
        raise AssertionError(f"{path}: no end record after {n} records: the stream was cut")


def wilson(k, n, z=1.959963984540054):
    """The 95 % Wilson score interval for k successes in n trials."""
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return max(0.0, c - h), min(1.0, c + h)


def expected(path):
    """The table's figures for one controller, from its records."""
    eps, steps, right, changes, last = [], 0, 0, 0, None
    for r in records(path):
        if r["kind"] == "episode":
            eps.append(r)
        elif r["kind"] == "step" and ("expert" in r or "gate_top" in r):
            # A gate's acting expert is its heaviest; its switches are the changes of it within episodes.
            acting = r.get("expert", r.get("gate_top"))
            steps += 1
            right += acting == r["terrain_kind"]
            changes += last is not None and last[0] == r["episode"] and last[1] != acting
            last = (r["episode"], acting)
    n, k = len(eps), sum(e["success"] for e in eps)
    lo, hi = wilson(k, n)
    out = {"episodes": n, "successes": k, "success_rate": k / n, "ci95_low": lo, "ci95_high": hi,
           "falls": sum(e["fell"] for e in eps),
           "mean_speed": sum(e["mean_speed"] for e in eps) / n, "peak_speed": max(e["max_speed"] for e in eps),
           "mean_torque": sum(e["mean_torque"] for e in eps) / n, "energy": sum(e["energy"] for e in eps) / n,
           "switches_per_episode": (sum(e["switches"] for e in eps) if eps and "switches" in eps[0] else changes) / n
           if steps else None,
           "selection_accuracy": right / steps if steps else None}
    return out


def main(out_dir):
    files = dict(csv.reader(open(os.path.join(out_dir, "results-records.csv"))))
    rows = list(csv.DictReader(open(os.path.join(out_dir, "results.csv"))))
    bad = []
    if [r["controller"] for r in rows] != list(files):
        bad.append(f"rows {[r['controller'] for r in rows]} are not the records' controllers {list(files)}")
    for row in rows:
        want = expected(os.path.join(out_dir, files[row["controller"]]))
        for key, value in want.items():
            got = row[key]
            if value is None:
                if got != "":
                    bad.append(f"{row['controller']}: {key} is {got}, expected none (no selection records)")
            elif got == "" or not math.isclose(float(got), value, rel_tol=1e-6, abs_tol=1e-6):
                bad.append(f"{row['controller']}: {key} is {got}, the records give {value}")
    for line in bad:
        print(line)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
