#!/usr/bin/python3
"""Rebuilds docs/RESULTS.md's generated blocks and docs/figures/results-*.png from scripts/results.sh's records.

Usage: scripts/results_docs.py ROOT OUT_DIR  (the programs on PATH; scripts/results.sh sets it).
Every figure comes from `metrics` on the records in OUT_DIR; this script only lays the numbers out. A block sits
between <!-- results:NAME --> and <!-- /results:NAME --> in docs/RESULTS.md; the prose around it is kept. A block
whose records are missing says which part of scripts/results.sh makes them. No dates and no paths of this machine
go into the blocks, so the same records give the same file."""
import collections
import csv
import io
import math
import os
import re
import subprocess
import sys

ROOT, OUT = sys.argv[1], sys.argv[2]
# BLOCKS=fig6,changing,...: rebuild only these blocks (default: all), from an OUT_DIR that holds their records alone.
BLOCKS = [b for b in os.environ.get("BLOCKS", "").split(",") if b]


def kinds_sh(name):
    """An array of scripts/kinds.sh (the one place the kinds and the courses are listed), as a list."""
    out = subprocess.run(["bash", "-c", f'. "$0/scripts/kinds.sh" && printf "%s\\n" "${{{name}[@]}}"', ROOT],
                         check=True, capture_output=True, text=True).stdout
    return out.splitlines()


KINDS = kinds_sh("KINDS7")
ASCENDING = kinds_sh("ASCENDING")
FIG = os.path.join(ROOT, "docs", "figures")


def cpu():
    """The CPU line every figure in docs names."""
    model = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
    return f"`{model}`, {os.cpu_count()} cores"


def rec(name):
    return os.path.join(OUT, name)


def have(*names):
    return all(os.path.exists(rec(n)) for n in names)


def metrics(*args):
    """metrics' CSV output as a list of rows (dicts)."""
    out = subprocess.run(["metrics", *args, "-f", "csv"], check=True, capture_output=True, text=True).stdout
    return list(csv.DictReader(io.StringIO(out)))


def plot(*args):
    """metrics with --plot, its table discarded."""
    subprocess.run(["metrics", *args], check=True, stdout=subprocess.DEVNULL)


def pct(row):
    """Success as '98 (93-99)': %, 95 % Wilson interval."""
    s, lo, hi = (100 * float(row[k]) for k in ("success_rate", "ci95_low", "ci95_high"))
    return f"{s:.0f} ({lo:.0f}-{hi:.0f})"


def levels(csv_path):
    """A levels table (share/terrains/*.csv): level -> (step cm, smooth degrees, rough degrees)."""
    rows = [l for l in open(csv_path) if l.strip() and not l.startswith("#")]
    return {int(r["level"]): (100 * float(r["stair_step_height_m"]), float(r["smooth_slope_deg"]),
                              float(r["rough_slope_deg"])) for r in csv.DictReader(rows)}


def unit(kind, table, level):
    step, smooth, rough = table[level]
    if kind.startswith("stairs"):
        return f"{step:g} cm"
    if kind.startswith("slope"):
        return f"{smooth:g} deg"
    if kind.startswith("rough"):
        return f"{rough:g} deg"
    return f"level {level}"


# The failure tables' junctions: an episode that ended within this distance of one, either side, ended at it
# (metrics failures --radius; metrics places every end).
JUNCTION_M = 1.5


def failure_places(terrain, files, labels):
    """{label: Counter(place)} of the failed episodes in files (labelled by labels, one a file) on terrain, placed by
    `metrics failures`: 'A -> B' at a junction from kind A into kind B, else 'on KIND' or on a strip."""
    shown = {"junction": lambda p: p.replace(">", " -> "), "segment": lambda p: f"on {p}",
             "spawn": lambda p: "on the spawn strip", "end": lambda p: "on the end strip"}
    out = collections.defaultdict(collections.Counter)
    for r in metrics("failures", "-t", terrain, "--radius", f"{JUNCTION_M:g}", *files,
                     *sum((["-l", l] for l in labels), [])):
        out[r["controller"]][shown[r["where"]](r["place"])] += int(r["failures"])
    return out


def missing(part):
    return f"*Not measured yet: `PARTS={part} STAGE=eval scripts/results.sh` makes these records.*\n"


def by_kind_level(files, labels):
    """metrics success by controller, kind and level: {(controller, kind, level): row}."""
    args = ["success", *files, *sum((["-l", l] for l in labels), []), "--by", "controller,terrain,direction,level"]
    out = {}
    for r in metrics(*args):
        kind = r["terrain"] if r["direction"] in ("", "none") else f"{r['terrain']}-{r['direction']}"
        out[(r["controller"], kind, int(r["level"]))] = r
    return out


def fig6():
    table = levels(os.path.join(ROOT, "share", "terrains", "levels.csv"))
    kinds = [k for k in KINDS if have(f"fig6-{k}-expert.rollout")]
    if not kinds:
        return missing("fig6")
    files, labels = [], []
    for k in kinds:
        files.append(rec(f"fig6-{k}-expert.rollout")); labels.append("expert")
    gen = [k for k in KINDS if have(f"fig6-{k}-generalist.rollout")]
    for k in gen:
        files.append(rec(f"fig6-{k}-generalist.rollout")); labels.append("generalist")
    if have("fig6-stairs-up-bezier.rollout"):
        files.append(rec("fig6-stairs-up-bezier.rollout")); labels.append("bezier")
    cells = by_kind_level(files, labels)
    plot("success", *files, *sum((["-l", l] for l in labels), []), "--by", "controller,terrain,direction,level",
         "--plot", os.path.join(FIG, "results-fig6.png"))
    out = ["| level | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for level in range(1, 11):
        row = [str(level)]
        for k in kinds:
            r = cells.get(("expert", k, level))
            text = f"{unit(k, table, level)}: **{pct(r)}**" if r else ""
            g = cells.get(("generalist", k, level))
            if g:
                text += f"<br>generalist {pct(g)}"
            row.append(text)
        out.append("| " + " | ".join(row) + " |")
    n = sorted({r["episodes"] for r in cells.values()})
    allk = metrics("success", *[rec(f"fig6-{k}-expert.rollout") for k in kinds], "--by", "terrain,direction")
    out.append("| all ten | " + " | ".join(f"**{pct(r)}**" for r in sorted(
        allk, key=lambda r: KINDS.index(r["terrain"] if r["direction"] in ("", "none")
                                        else f"{r['terrain']}-{r['direction']}"))) + " |")
    return ("\n".join(out) + f"\n\nSuccess in % (95 % Wilson interval), {', '.join(n)} episodes a cell "
            f"(2 tiles x 50 spawns a level); {cpu()}. Experts: share/policies/KIND.policy on its own kind"
            + (f"; generalist: share/policies/generalist.policy on {len(gen)} of the seven kinds" if gen else
               "; the generalist's grids are not measured yet (`PARTS=generalist`)") + ".\n\n"
            "![Fig. 6: success by difficulty, one panel per kind](figures/results-fig6.png)\n")


def level10(kinds, what):
    """metrics episodes by kind and level, level 10 rows of the experts' runs: {kind: row}."""
    files = [rec(f"fig6-{k}-expert.rollout") for k in kinds]
    rows = metrics("episodes", *files, "--by", "terrain,direction,level")
    out = {}
    for r in rows:
        kind = r["terrain"] if r["direction"] in ("", "none") else f"{r['terrain']}-{r['direction']}"
        if int(r["level"]) == 10:
            out[kind] = r
    return out


def fig7():
    paper = {"stairs-up": "84.99", "slope-up": "89.37", "rough-up": "86.45"}
    kinds = [k for k in ASCENDING if have(f"fig6-{k}-expert.rollout")]
    lines = []
    if kinds:
        ten = level10(kinds, "mean_torque")
        lines += ["| kind, level 10 | ours: mean torque summed over the 16 joints (N m) | paper (N m) |", "|---|---|---|"]
        for k in kinds:
            lines.append(f"| {k} ({unit(k, levels(os.path.join(ROOT, 'share/terrains/levels.csv')), 10)}) | "
                         f"{float(ten[k]['mean_torque']):.1f} (mean of {ten[k]['episodes']} episodes) | {paper[k]} |")
        lines.append("")
    else:
        lines.append(missing("fig6"))
    traces = [k for k in ASCENDING if have(f"trace-{k}.rollout")]
    if traces:
        plot("series", "-q", "torque", rec("trace-stairs-up.rollout"), "-l", "stairs-up expert, 10 cm steps",
             "--plot", os.path.join(FIG, "results-fig7-torque.png"))
        lines += ["One crossing each (step records, `metrics series -q torque`; per joint from the same records):", "",
                  "| crossing (level 10) | mean summed torque (N m) | highest (N m) | legs (12 joints) | wheels (4) | "
                  "joint-steps at the effort limit |", "|---|---|---|---|---|---|"]
        for k in traces:
            s = joint_torques(rec(f"trace-{k}.rollout"))
            lines.append(f"| {k} | {s['sum']:.1f} | {s['peak']:.1f} | {s['legs']:.1f} | {s['wheels']:.1f} | "
                         f"{s['saturated']:.1f} % |")
        lines += ["", "![Fig. 7: torque summed over joints, one crossing of 10 cm steps](figures/results-fig7-torque.png)"]
    return "\n".join(lines) + "\n"


def joint_torques(path):
    """Mean |tau| per joint group over one run's step records, and the share of joint-steps at the effort limit."""
    header, records = unpack(path)
    steps = [r["joint_torque"] for r in records if r["kind"] == "step"]
    names = header["joint_names"]
    limit = [3.43 if n.endswith("_W") else 6.86 for n in names]  # robots/wheely.urdf's efforts
    n = len(steps)
    per = [sum(abs(s[j]) for s in steps) / n for j in range(len(names))]
    legs = sum(p for p, nm in zip(per, names) if not nm.endswith("_W"))
    sat = sum(abs(s[j]) >= 0.99 * limit[j] for s in steps for j in range(len(names))) / (n * len(names))
    peak = max(sum(abs(t) for t in s) for s in steps)
    return {"sum": sum(per), "peak": peak, "legs": legs, "wheels": sum(per) - legs, "saturated": 100 * sat}


def fig8():
    kinds = [k for k in ASCENDING if have(f"fig6-{k}-expert.rollout")]
    if not kinds:
        return missing("fig6")
    ten = level10(kinds, "mean_speed")
    plot("episodes", *[rec(f"fig6-{k}-expert.rollout") for k in kinds], "--by", "terrain,direction,level",
         "--plot-y", "mean_speed", "--plot", os.path.join(FIG, "results-fig8-speed.png"))
    lines = ["| kind, level 10 | mean speed (m/s) | peak speed (m/s) | episode (s) | success | paper |", "|---|---|---|---|---|---|"]
    for k in kinds:
        r = ten[k]
        p = "1.57 m/s mean, 3.37 peak, 34 s" if k == "stairs-up" else ""
        lines.append(f"| {k} | {float(r['mean_speed']):.2f} | {float(r['peak_speed']):.2f} | "
                     f"{float(r['duration']):.1f} | {100 * float(r['success_rate']):.0f} % | {p} |")
    return ("\n".join(lines) + f"\n\nMeans over the level's {ten[kinds[0]]['episodes']} episodes (`metrics episodes "
            "--by terrain,direction,level`), failures included; peak: the highest of any episode. " + cpu() + ".\n\n"
            "![Fig. 8: mean speed by difficulty](figures/results-fig8-speed.png)\n")


def bezier():
    lines = []
    table = levels(os.path.join(ROOT, "share/terrains/levels.csv"))
    if have("fig6-stairs-up-bezier.rollout"):
        rows = metrics("success", rec("fig6-stairs-up-bezier.rollout"), "--by", "level")
        lines += ["| level | " + " | ".join(str(int(r["level"])) for r in rows) + " |", "|---|" + "---|" * len(rows),
                  "| step | " + " | ".join(unit("stairs-up", table, int(r["level"])) for r in rows) + " |",
                  "| Bezier gait, success | " + " | ".join(pct(r) for r in rows) + " |", ""]
    else:
        lines.append(missing("bezier"))
    if have("bezier-flat.rollout"):
        r = metrics("episodes", rec("bezier-flat.rollout"), "--by", "controller")[0]
        progress = float(r["distance_covered"]) / float(r["duration"])
        lines.append(f"Flat ground, {r['episodes']} episodes of 60 s: progress toward the goal "
                     f"{progress:.3f} m/s (distance covered / duration; the paper's old controller: 0.093 m/s).")
    else:
        lines.append(missing("bezier"))
    return "\n".join(lines) + "\n"


def beyond():
    kinds = [k for k in ASCENDING if have(f"beyond-{k}-expert.rollout")]
    if not kinds:
        return missing("beyond")
    table = levels(os.path.join(ROOT, "share/terrains/beyond.csv"))
    files = [rec(f"beyond-{k}-expert.rollout") for k in kinds]
    cells = by_kind_level(files, ["expert"] * len(files))
    plot("success", *files, *sum((["-l", "expert"] for _ in files), []),
         "--by", "controller,terrain,direction,level", "--plot", os.path.join(FIG, "results-beyond.png"))
    lines = ["| level | " + " | ".join(kinds) + " |", "|---|" + "---|" * len(kinds)]
    for level in range(1, 11):
        lines.append(f"| {level} | " + " | ".join(
            f"{unit(k, table, level)}: {pct(cells[('expert', k, level)])}" if ("expert", k, level) in cells else ""
            for k in kinds) + " |")
    return ("\n".join(lines) + f"\n\n{sorted({r['episodes'] for r in cells.values()})[0]} episodes a cell; "
            + cpu() + ".\n\n![Past the paper](figures/results-beyond.png)\n")


def mixture(prefix="course"):
    """The mixture, its oracle and the single policies on one set of three courses (course1-3 or pastcourse1-3)."""
    courses = [c for c in (f"{prefix}{i}" for i in (1, 2, 3))
               if have(f"{c}.mp", f"{c}-moe.rollout", f"{c}-oracle.rollout")]
    if not courses:
        return missing(f"{prefix}s")
    singles = sorted({m.group(1) for c in courses for f in os.listdir(OUT)
                      if (m := re.fullmatch(rf"{c}-single-(.+)\.rollout", f))})
    singles = [s for s in singles if all(have(f"{c}-single-{s}.rollout") for c in courses)]
    controllers = [("mixture", "moe"), ("oracle", "oracle")] + [(s, f"single-{s}") for s in singles]
    files, labels = [], []
    for label, suffix in controllers:
        for c in courses:
            files.append(rec(f"{c}-{suffix}.rollout")); labels += ["-l", label]
    rows = metrics("summary", *files, *labels)
    lines = ["| controller | success (%) | episodes | falls | selection accuracy | mean delay (s) | switches / episode "
             "| mean speed (m/s) | peak (m/s) | energy (J) | energy per m (J/m) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        sel = (f"{100 * float(r['selection_accuracy']):.1f} %", f"{float(r['mean_delay_s']):.2f}",
               f"{float(r['switches_per_episode']):.1f}") if r["selection_accuracy"] else ("", "", "")
        lines.append(f"| {r['controller']} | **{pct(r)}** | {r['episodes']} | {r['falls']} | {sel[0]} | {sel[1]} | "
                     f"{sel[2]} | {float(r['mean_speed']):.2f} | {float(r['peak_speed']):.2f} | "
                     f"{float(r['energy']):.0f} | {float(r['energy_per_m']):.1f} |")
    per = ["", "Success per course (%, 95 % interval):", "",
           "| controller | " + " | ".join(courses) + " |", "|---|" + "---|" * len(courses)]
    for label, suffix in controllers:
        per.append(f"| {label} | " + " | ".join(
            pct(metrics("success", rec(f"{c}-{suffix}.rollout"), "--by", "controller")[0]) for c in courses) + " |")
    fails = collections.defaultdict(collections.Counter)
    for c in courses:
        for label, places in failure_places(rec(f"{c}.mp"), [rec(f"{c}-{suffix}.rollout") for _, suffix in controllers],
                                            [label for label, _ in controllers]).items():
            fails[label] += places
    places = sorted({p for c in fails.values() for p in c}, key=lambda p: (-sum(c[p] for c in fails.values()), p))
    per += ["", f"Where the failed episodes ended: \"A -> B\" within {JUNCTION_M:g} m of a junction from kind A into "
            "kind B (either side of it), else on the kind (the episode records' final position on the course):", "",
            "| place | " + " | ".join(label for label, _ in controllers) + " |", "|---|" + "---|" * len(controllers)]
    for p in places:
        per.append(f"| {p} | " + " | ".join(str(fails[label][p] or "") for label, _ in controllers) + " |")
    text = ("\n".join(lines + per) + f"\n\n{cpu()}. Single policies: every shipped .policy file.\n")
    if prefix != "course":
        return text
    plot("selection", rec("course1-moe.rollout"), "-l", "mixture", "-e", "0", "--plot",
         os.path.join(FIG, "results-selection.png"))
    plot("path", rec("course1-moe.rollout"), "-l", "mixture", "-e", "0", "-t", rec("course1.mp"), "--plot",
         os.path.join(FIG, "results-crossing.png"))
    return (text + "\n![The acting expert against the true kind, course 1, episode 0](figures/results-selection.png)\n\n"
            "![Side view of that crossing](figures/results-crossing.png)\n")


CHANGING_SETS = [("table2", "Table II"), ("past", "Past the paper")]


def unpack(path):
    """A msgpack stream's header and an iterator over its records, which ends at the end record (docs/formats.md)."""
    import msgpack  # Debian python3-msgpack
    u = msgpack.Unpacker(open(path, "rb"), raw=False, strict_map_key=False)

    def records():
        n = 0
        for r in u:
            if "end_of_stream" in r:
                if r.get("records") != n:
                    sys.exit(f"{path}: the end record counts {r.get('records')} records, {n} came before it")
                return
            n += 1
            yield r
    return next(u), records()


def pairs_per_row(terrain):
    """The fewest and most ordered pairs of kinds that meet at a junction in one row of a grid of courses, from its
    course segment records (in order along each course)."""
    header, records = unpack(terrain)
    kinds = collections.defaultdict(list)  # (row, col) -> the kinds of its segments
    for r in records:
        if r.get("role") == "course":
            kinds[(r["row"], r["col"])].append(r["type"] if r["type"] == "flat" else f"{r['type']}-{r['direction']}")
    per = [len({p for col in range(header["cols"]) for p in zip(kinds[(row, col)], kinds[(row, col)][1:])})
           for row in range(header["rows"])]
    return min(per), max(per)


def level_range(table, first, last):
    """'1-10 cm steps, 0-14.5 degree slopes' for levels first..last of a levels table (a header's levels)."""
    rows = {r["level"]: r for r in table}
    lo, hi = rows[first], rows[last]
    return (f"{100 * lo['stair_step_height_m']:g}-{100 * hi['stair_step_height_m']:g} cm steps, smooth slopes of "
            f"{lo['smooth_slope_deg']:g}-{hi['smooth_slope_deg']:g} degrees and rough ones of "
            f"{lo['rough_slope_deg']:g}-{hi['rough_slope_deg']:g}, up and down")


def changing_set(name, title):
    """One grid of random courses: the controllers' table, per seed, and where they failed."""
    seeds = sorted(int(m.group(1)) for f in os.listdir(OUT)
                   if (m := re.fullmatch(rf"changing-{name}-s(\d+)-moe\.rollout", f))
                   and have(f"changing-{name}-s{m.group(1)}-oracle.rollout"))
    if not seeds or not have(f"changing-{name}.mp"):
        return None
    def runs(suffix):
        return [rec(f"changing-{name}-s{s}-{suffix}.rollout") for s in seeds]
    def complete(suffix):
        return all(have(f"changing-{name}-s{s}-{suffix}.rollout") for s in seeds)
    singles = sorted({m.group(1) for f in os.listdir(OUT)
                      if (m := re.fullmatch(rf"changing-{name}-s\d+-single-(.+)\.rollout", f))})
    singles = [p for p in singles if complete(f"single-{p}")]
    counts = {p: [metrics("success", f, "--by", "controller")[0] for f in runs(f"single-{p}")] for p in singles}
    successes = {p: sum(int(r["successes"]) for r in counts[p]) for p in singles}
    episodes = {p: sum(int(r["episodes"]) for r in counts[p]) for p in singles}
    experts = [p for p in singles if p not in ("generalist", "student")]  # single_policies' order: those two last
    best = max(experts, key=lambda p: (successes[p], -experts.index(p))) if experts else None
    def named(suffix, arg):
        return os.path.basename(unpack(runs(suffix)[0])[0]["args"][arg])
    controllers = [("mixture", f"mixture, shipped selector ({named('moe', 'selector')})", "moe")]
    if complete("moe-refit"):
        controllers.append(("mixture-refit", f"mixture, refitted selector ({named('moe-refit', 'selector')})", "moe-refit"))
    if complete("gate"):
        controllers.append(("gate", f"soft gate ({named('gate', 'gate')})", "gate"))
    if "student" in singles:
        controllers.append(("student", "student (student.policy)", "single-student"))
    if "generalist" in singles:
        controllers.append(("generalist", "generalist", "single-generalist"))
    if best:
        controllers.append(("best-single", f"best single policy ({best}.policy)", f"single-{best}"))
    controllers.append(("oracle", "oracle", "oracle"))
    files, labels = [], []
    for label, _, suffix in controllers:
        for f in runs(suffix):
            files.append(f); labels += ["-l", label]
    rows = {r["controller"]: r for r in metrics("summary", *files, *labels)}
    terrain, _ = unpack(rec(f"changing-{name}.mp"))
    terrain_args = terrain["args"]
    head = unpack(runs("moe")[0])[0]
    first, last = terrain["first_level"], terrain["first_level"] + terrain["rows"] - 1
    n_courses = terrain["rows"] * terrain["cols"]
    tiles = head["args"].get("tiles") or ""
    lo, hi = pairs_per_row(rec(f"changing-{name}.mp"))
    k = len(terrain["kinds"].split(","))
    seg_lo, seg_hi = terrain["segment_length"]
    pairs = (f"every ordered pair of different kinds ({k * (k - 1)}) meets at a junction in every row" if lo == k * (k - 1)
             else f"{lo if lo == hi else f'{lo}-{hi}'} of the {k * (k - 1)} ordered pairs of different kinds meet at a "
             "junction in each row")
    levels_file = os.path.basename(terrain_args.get("levels") or "levels.csv")
    per_tile = head["episodes_per_tile"]
    out = [f"**{title}**: {n_courses} courses (`terrain-gen --random-courses"
           + (f" --levels share/terrains/{levels_file}" if levels_file != "levels.csv" else "")
           + (f" --first-level {first}" if first > 1 else "")
           + f" --rows {terrain['rows']} --cols {terrain['cols']} --segments {terrain['segments']} --segment-length "
           f"{seg_lo},{seg_hi} --seed {terrain['seed']}`), levels "
           f"{first}-{last} ({level_range(terrain['levels'], first, last)}), {terrain['cols']} courses a level, each "
           f"{terrain['segments']} segments of {seg_lo}-{seg_hi} m of random kinds after a {terrain['strip_length']:g} m spawn strip; {pairs}. "
           f"{per_tile} episode{'s' if per_tile != 1 else ''} a course from each spawn seed "
           f"({' and '.join(map(str, seeds))}), {head['episode_length']:g} s episodes"
           + (f"; only the courses (tiles) {tiles}" if tiles else "") + ". The mixtures: `moe-run --selector FILE` over "
           f"the seven experts (share/policies/KIND.policy) with `--default-expert {head['args']['default-expert']}`; the "
           "soft gate: `moe-run --gate FILE`; the oracle: `moe-run --oracle`, the true kind's expert; single policies: "
           "`rollout --policy`.", "",
           "| controller | success (%) | episodes | falls | selection accuracy | mean delay (s) | switches / episode "
           "| mean speed (m/s) |", "|---|---|---|---|---|---|---|---|"]
    for label, shown, _ in controllers:
        r = rows[label]
        sel = (f"{100 * float(r['selection_accuracy']):.1f} %", f"{float(r['mean_delay_s']):.2f}",
               f"{float(r['switches_per_episode']):.1f}") if r["selection_accuracy"] else ("", "", "")
        out.append(f"| {shown} | **{pct(r)}** | {r['episodes']} | {r['falls']} | {sel[0]} | {sel[1]} | {sel[2]} | "
                   f"{float(r['mean_speed']):.2f} |")
    out += ["", "By spawn seed (%, 95 % interval; successes of episodes):", "",
            "| controller | " + " | ".join(f"seed {s}" for s in seeds) + " |", "|---|" + "---|" * len(seeds)]
    for _, shown, suffix in controllers:
        cells = []
        for f in runs(suffix):
            r = metrics("success", f, "--by", "controller")[0]
            cells.append(f"{pct(r)}; {r['successes']} of {r['episodes']}")
        out.append(f"| {shown} | " + " | ".join(cells) + " |")
    out += ["", "Every single policy, the spawn seeds pooled: " + ", ".join(
        f"{p} {100 * successes[p] / episodes[p]:.1f} % ({successes[p]} of {episodes[p]})" for p in singles)
        + " (best single policy: the shipped policy other than the generalist and the student with the most successes)."]
    fails = failure_places(rec(f"changing-{name}.mp"), [f for _, _, suffix in controllers for f in runs(suffix)],
                           [label for label, _, suffix in controllers for _ in runs(suffix)])
    places = sorted({p for c in fails.values() for p in c}, key=lambda p: (-sum(c[p] for c in fails.values()), p))
    out += ["", f"Where the failed episodes ended: \"A -> B\" within {JUNCTION_M:g} m of a junction from kind A into "
            "kind B (either side of it), else on the kind (the episode records' final position along the course):", "",
            "| place | " + " | ".join(shown for _, shown, _ in controllers) + " |", "|---|" + "---|" * len(controllers),
            "| failed episodes | " + " | ".join(str(sum(fails[l].values())) for l, _, _ in controllers) + " |",
            f"| within {JUNCTION_M:g} m of a junction | " + " | ".join(
                str(sum(v for p, v in fails[l].items() if "->" in p)) for l, _, _ in controllers) + " |"]
    for p in places:
        out.append(f"| {p} | " + " | ".join(str(fails[l][p] or "") for l, _, _ in controllers) + " |")
    return "\n".join(out) + "\n"


def gate_weights():
    """`metrics gate` on the gate's runs of each changing-terrain set: its weights by the kind under the robot (a
    drift to uniform weights, or a fall onto one expert, shows here)."""
    out = []
    for name, title in CHANGING_SETS:
        files = sorted(f for f in os.listdir(OUT) if re.fullmatch(rf"changing-{name}-s\d+-gate\.rollout", f))
        if not files:
            continue
        rows = metrics("gate", *(rec(f) for f in files))
        experts = [k[2:] for k in rows[0] if k.startswith("w_")]
        seeds = ", ".join(re.search(r"-s(\d+)-", f).group(1) for f in files)
        out += [f"**{title}** (spawn seeds {seeds}):", "",
                "| kind under the robot | steps | heaviest is the kind's | entropy | " + " | ".join(experts) + " |",
                "|---|---|---|---|" + "---|" * len(experts)]
        for r in rows:
            out.append(f"| {r['terrain_kind']} | {r['steps']} | {100 * float(r['top_is_truth']):.1f} % | "
                       f"{float(r['entropy']):.2f} | " + " | ".join(f"{float(r['w_' + e]):.2f}" for e in experts) + " |")
        out.append("")
    if not out:
        return missing("changing")
    k = len(experts)
    return ("\n".join(out) + "\nThe soft gate's weights on the changing-terrain courses above, by the kind under the "
            "robot (`metrics gate` on its step records): the share of steps whose heaviest expert is that kind's, the weights' "
            f"mean entropy (nats; uniform over {k} experts: {math.log(k):.2f}; one expert alone: 0) and each expert's "
            "mean weight.\n")


def on_own_grids():
    """The gate and the student against each kind's expert on that kind's Fig. 6 grid (all ten levels pooled)."""
    others = [c for c in ("gate", "student") if any(have(f"fig6-{k}-{c}.rollout") for k in KINDS)]
    kinds = [k for k in KINDS if have(f"fig6-{k}-expert.rollout") and all(have(f"fig6-{k}-{c}.rollout") for c in others)]
    if not others or not kinds:
        return ""
    out = ["", f"The {' and the '.join(others)} on each kind's own grid (Fig. 6's grids and spawns, all ten levels "
           "pooled), against that kind's expert (success %, 95 % interval; episodes):", "",
           "| kind | expert | " + " | ".join(f"{c} | {c} - expert (points)" for c in others) + " |",
           "|---|---|" + "---|---|" * len(others)]
    for k in kinds:
        e = metrics("success", rec(f"fig6-{k}-expert.rollout"), "--by", "controller")[0]
        cells = []
        for c in others:
            g = metrics("success", rec(f"fig6-{k}-{c}.rollout"), "--by", "controller")[0]
            cells.append(f"**{pct(g)}**; {g['episodes']} | "
                         f"{100 * (float(g['success_rate']) - float(e['success_rate'])):+.1f}")
        out.append(f"| {k} | {pct(e)}; {e['episodes']} | " + " | ".join(cells) + " |")
    return "\n".join(out) + "\n"


def changing():
    """Changing terrain: the mixtures, the gate, the student, the generalist, the best single policy and the oracle on
    two grids of random mixed courses (scripts/results.sh's part changing), and the gate and the student on each kind's
    own grid."""
    sets = [t for t in (changing_set(n, title) for n, title in CHANGING_SETS) if t]
    if not sets:
        return missing("changing")
    sets.append(on_own_grids())
    return ("\n".join(sets) + "\nSuccess pooled over the spawn seeds, 95 % Wilson intervals; selection columns from the "
            "step records of the mixtures and the gate (the gate's acting expert: its heaviest; switches: changes of it); "
            "places on the spawn or end strip are before the first segment or after the last. " + cpu() + ".\n")


CHANGING_SECTION = """## Changing terrain

The mixture of experts (with the shipped selector and with a refitted one), the soft gate, the student, the
generalist, the best single policy and the oracle on fresh random courses of all seven kinds, at Table II's levels and past them, from two
spawn seeds (scripts/results.sh's part `changing`).

<!-- results:changing -->
<!-- /results:changing -->

<!-- results:gate-weights -->
<!-- /results:gate-weights -->

"""


def trainlog(name):
    """A shipped training log as a msgpack wheely.trainlog in OUT (the older ones are ppo-train's JSON Lines)."""
    import json
    import msgpack  # Debian python3-msgpack
    shipped = os.path.join(ROOT, "share", "policies", name)
    if not name.endswith(".jsonl"):
        return shipped
    out = rec(name.replace(".jsonl", ".trainlog"))
    with open(shipped) as src, open(out + ".tmp", "wb") as dst:
        for line in src:
            dst.write(msgpack.packb(json.loads(line), use_bin_type=True))
    os.replace(out + ".tmp", out)
    return out


def shipped_curves(logs, figure):
    """The (name, log) pairs of share/policies/ that exist, drawn as one figure of curves labelled NAME.policy."""
    logs = [(n, f) for n, f in logs if os.path.exists(os.path.join(ROOT, "share", "policies", f))]
    if logs:
        plot("curve", *[trainlog(f) for _, f in logs], *sum((["-l", f"{n}.policy"] for n, _ in logs), []), "--plot",
             os.path.join(FIG, figure))
    return logs


def curves():
    """The shipped policies' learning curves, one panel per quantity; the stale figures of docs/ redrawn."""
    plot("curve", trainlog("flat-train.jsonl"), "-l", "flat.policy, base run", "--plot",
         os.path.join(FIG, "flat-expert-curve.png"))
    plot("curve", trainlog("climber-train.jsonl"), "-l", "climber.policy", "--plot",
         os.path.join(FIG, "stairs-up-level-curve.png"))
    logs = shipped_curves([("stairs-down", "stairs-down-train.trainlog"), ("slope-down", "slope-down-train.trainlog"),
                           ("rough-down", "rough-down-train.trainlog"), ("generalist", "generalist-train.trainlog")],
                          "results-curves-finetuned.png")
    # The last stage of flat.policy and slope-down.policy: 200 iterations under harder randomisation.
    dr_logs = shipped_curves([("flat", "flat-dr-train.trainlog"), ("slope-down", "slope-down-dr-train.trainlog")],
                             "results-curves-randomisation.png")
    # The climbing specialists past Table II: from the climber (stairs-up.md, slope-up.md), from slope-up (rough-up.md).
    past_logs = shipped_curves([("stairs-up", "stairs-up-train.trainlog"), ("slope-up", "slope-up-train.trainlog"),
                                ("rough-up", "rough-up-train.trainlog")], "results-curves-past.png")
    if have("fig6-stairs-up-expert.rollout"):
        plot("success", rec("fig6-stairs-up-expert.rollout"), "-l", "stairs-up.policy", "--by",
             "controller,terrain,direction,level", "--plot", os.path.join(FIG, "stairs-up-expert-success.png"))
    text = ("Each a panel per quantity (`metrics curve LOG --plot`): flat.policy's base run "
            "(share/policies/flat-train.jsonl) and the climber, climber.policy (climber-train.jsonl), the four fine-tuned "
            "from it "
            f"({', '.join(n for n, _ in logs)}; slope-down's first stage)")
    if dr_logs:
        text += (f", and the last stage of {' and '.join(n + '.policy' for n, _ in dr_logs)}: 200 iterations under "
                 "harder randomisation (" + ", ".join(f for _, f in dr_logs) + ")")
    if past_logs:
        names = [n + ".policy" for n, _ in past_logs]
        listed = " and ".join([", ".join(names[:-1]), names[-1]] if len(names) > 1 else names)
        text += (f", and the climbing specialists past Table II ({listed}; "
                 "one curriculum a grid, the levels past the table numbered 11-20)")
    text += (". Success over the last 200 finished training episodes; level: the curriculum's mean.\n\n"
             "![flat.policy, base run](figures/flat-expert-curve.png)\n\n"
             "![the climber, climber.policy](figures/stairs-up-level-curve.png)\n\n"
             "![fine-tuned from the climber](figures/results-curves-finetuned.png)\n")
    if dr_logs:
        text += "\n![under harder randomisation](figures/results-curves-randomisation.png)\n"
    if past_logs:
        text += "\n![past Table II](figures/results-curves-past.png)\n"
    return text


def main():
    path = os.path.join(ROOT, "docs", "RESULTS.md")
    text = open(path).read()
    if "<!-- results:changing -->" not in text:  # the section, once, before the learning curves
        at = text.find("## Learning curves of the shipped policies")
        text = text[:at] + CHANGING_SECTION + text[at:] if at >= 0 else text + "\n" + CHANGING_SECTION
    for name, make in (("fig6", fig6), ("fig7", fig7), ("fig8", fig8), ("bezier", bezier), ("beyond", beyond),
                       ("mixture", mixture), ("mixture-past", lambda: mixture("pastcourse")), ("changing", changing),
                       ("gate-weights", gate_weights), ("curves", curves)):
        pattern = re.compile(rf"(<!-- results:{name} -->\n).*?(<!-- /results:{name} -->)", re.S)
        if not pattern.search(text):
            sys.exit(f"{path}: no <!-- results:{name} --> ... <!-- /results:{name} --> block")
        if BLOCKS and name not in BLOCKS:  # only the blocks asked for; the others keep their text
            continue
        block = make()
        text = pattern.sub(lambda m: m.group(1) + block + m.group(2), text)
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


if __name__ == "__main__":
    main()
