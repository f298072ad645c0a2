#!/usr/bin/env python3
"""Checks a controller written by rollout or moe-run --export against the controller itself.

usage: check_export.py onnx|c KIND MODEL RECORD [--source FILE --sim-header FILE]

KIND is policy, student, gate or selector. RECORD is the controller's own rollout or moe-run stream, written with
--history 0.02 --history-every 0.02 so that every control step has a one-row history record (the observation the
controller acted on) before its step record (the action it took; a gate's gate_weights, a mixture's probs).

onnx: onnx.checker.check_model with full_check and strict shape inference must pass, then OpenCV's ONNX importer
(cv2.dnn, an evaluator we did not write) runs the file step by step, the caller's way: the history input is the
episode's first observation repeated at its start, then each step's next_history output.
c: the file is compiled alone, and with tests/e2e/export_driver.c, by the system C compiler
(-std=c99 -Wall -Wextra -Werror -pedantic), and the driver runs the same observations.

Every action (and a gate's weights, a selector's probabilities at each of the mixture's selections) must agree
with the recorded one to 1e-5: |exported - recorded| <= 1e-5 x max(1, |recorded|), absolute up to magnitude 1,
relative above. The joint targets must be the simulator's of the exported action, to the same 1e-5: the default
pose from wheely-sim's header (--sim-header, its JSON header line) plus the action clipped and scaled by the
--source file's simulator settings (the action itself is checked against the recorded one; a wheel's scale of 5
would multiply its difference). Prints the largest differences; exits 1 on the first disagreement.
"""
import json
import os
import subprocess
import sys
import tempfile

import msgpack
import numpy as np

TOLERANCE = 1e-5
OBS = 52


def fail(msg):
    print("check_export: " + msg, file=sys.stderr)
    sys.exit(1)


def read_stream(path):
    with open(path, "rb") as f:
        return list(msgpack.Unpacker(f, raw=False, strict_map_key=False))


def episodes(record):
    """Per episode: its observations (float32 rows) and step records, in step order."""
    header, out = record[0], {}
    for r in record[1:]:
        kind = r.get("kind")
        if kind not in ("history", "step"):
            continue
        e = out.setdefault(r["episode"], {"obs": [], "steps": []})
        if kind == "history":
            if r["steps"] != 1 or r["obs_size"] != OBS:
                fail("expected one-row history windows (--history 0.02 --history-every 0.02)")
            e["obs"].append(np.array(r["obs"], dtype=np.float32))
        else:
            e["steps"].append(r)
    for n, e in out.items():
        if len(e["obs"]) != len(e["steps"]):
            fail(f"episode {n}: {len(e['obs'])} observations for {len(e['steps'])} steps")
    return header, [out[k] for k in sorted(out)]


class Worst:
    """The largest difference seen per quantity, checked against the tolerance as it comes."""

    def __init__(self):
        self.worst, self.count = {}, {}

    def check(self, what, got, want, where):
        got, want = np.asarray(got, dtype=np.float64), np.asarray(want, dtype=np.float64)
        if got.shape != want.shape:
            fail(f"{where}: {what} has shape {got.shape}, expected {want.shape}")
        diff = np.abs(got - want)
        bound = TOLERANCE * np.maximum(1.0, np.abs(want))
        if not np.all(diff <= bound):
            i = int(np.argmax(diff - bound))
            fail(f"{where}: {what}[{i}] = {got.flat[i]!r}, recorded {want.flat[i]!r} (difference {diff.flat[i]:.3g})")
        self.worst[what] = max(self.worst.get(what, 0.0), float(diff.max()))
        self.count[what] = self.count.get(what, 0) + 1

    def report(self, label):
        if not self.count:
            fail("nothing was compared")
        parts = [f"{k}: {self.count[k]} compared, largest difference {self.worst[k]:.3g}" for k in sorted(self.count)]
        print(f"{label}: " + "; ".join(parts))


def targets_reference(source, sim_header):
    """The simulator's joint targets of an action: wheely-sim's default pose, the source file's scales and clip."""
    with open(source, "rb") as f:
        sim = msgpack.unpackb(f.read(), raw=False, strict_map_key=False)["sim"]
    with open(sim_header) as f:
        header = json.loads(f.readline())
    q0 = np.array(header["default_joint_pos"], dtype=np.float64)
    velocity = np.array([c == "velocity" for c in header["joint_control"]])
    scale = np.where(velocity, sim["wheel-action-scale"], sim["leg-action-scale"])
    offset = np.where(velocity, 0.0, q0)
    clip = sim["action-clip"]
    return lambda a: offset + scale * np.clip(np.asarray(a, dtype=np.float64), -clip, clip)


def selections(header, n_steps):
    """The mixture's selection steps (0-based) of an episode of n_steps: once a whole window is seen, every
    select_steps steps."""
    s = header["controller_settings"]
    window = int(round(s["window_s"] / header["control_dt"]))
    every = int(s["select_steps"])
    return window, [n for n in range(n_steps) if n + 1 >= window and (n + 1 - window) % every == 0]


def check_onnx(kind, path, header, eps, targets):
    import cv2
    import onnx

    model = onnx.load(path)
    onnx.checker.check_model(model, full_check=True)
    inferred = onnx.shape_inference.infer_shapes(model, check_type=True, strict_mode=True)
    meta = {p.key: p.value for p in model.metadata_props}
    if meta.get("wheely.kind") != kind:
        fail(f"{path}: metadata wheely.kind is {meta.get('wheely.kind')!r}, expected {kind}")
    history = int(meta["wheely.history"])
    declared = {o.name: [d.dim_value for d in o.type.tensor_type.shape.dim] for o in model.graph.output}
    for o in inferred.graph.output:
        if [d.dim_value for d in o.type.tensor_type.shape.dim] != declared[o.name]:
            fail(f"{path}: shape inference disagrees with the declared shape of {o.name}")
    outputs = [o.name for o in model.graph.output]
    net = cv2.dnn.readNetFromONNX(path)
    worst = Worst()
    for e_index, e in enumerate(eps):
        hist = None
        window, due = selections(header, len(e["steps"])) if kind == "selector" else (0, [])
        for n, (obs, step) in enumerate(zip(e["obs"], e["steps"])):
            where = f"episode {e_index} step {n}"
            if history and n == 0:
                hist = np.tile(obs, history)[None, :]
            net.setInput(obs[None, :], "obs")
            if history:
                net.setInput(hist, "history")
            got = dict(zip(outputs, net.forward(outputs)))
            if history:
                expect_next = np.concatenate([hist[0], obs])[OBS:]
                worst.check("next_history", got["next_history"].reshape(-1), expect_next, where)
                hist = got["next_history"].reshape(1, -1).copy()
            if kind == "selector":
                if n in due:
                    worst.check("probs", got["probs"].reshape(-1), step["probs"], where)
                continue
            action = got["action"].reshape(-1)
            worst.check("action", action, step["action"], where)
            worst.check("joint_target", got["joint_target"].reshape(-1), targets(action), where)
            if kind == "gate":
                worst.check("weights", got["weights"].reshape(-1), step["gate_weights"], where)
    worst.report(f"{os.path.basename(path)} (onnx.checker full_check, OpenCV {cv2.__version__})")


def check_c(kind, path, header, eps, targets):
    here = os.path.dirname(os.path.abspath(__file__))
    name = os.path.splitext(os.path.basename(path))[0]
    ident = "".join(c if c.isalnum() or c == "_" else "_" for c in name)
    if ident[0].isdigit():
        ident = "model_" + ident
    flags = ["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O2"]
    code = {"policy": 1, "student": 2, "gate": 3, "selector": 4}[kind]
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["cc", *flags, "-c", path, "-o", os.path.join(tmp, "model.o")], check=True)
        driver = os.path.join(tmp, "driver")
        subprocess.run(["cc", *flags, f'-DMODEL_FILE="{os.path.abspath(path)}"', f"-DNAME={ident}",
                        f"-DUPPER={ident.upper()}", f"-DKIND={code}", os.path.join(here, "export_driver.c"),
                        "-o", driver, "-lm"], check=True)
        lines, expected = [], []
        for e_index, e in enumerate(eps):
            lines.append("r")
            _, due = selections(header, len(e["steps"])) if kind == "selector" else (0, [])
            for n, (obs, step) in enumerate(zip(e["obs"], e["steps"])):
                lines.append("o " + " ".join("%.9g" % v for v in obs))
                if kind != "selector":
                    expected.append((f"episode {e_index} step {n}", step))
                elif n in due:
                    lines.append("c")
                    expected.append((f"episode {e_index} step {n}", step))
        out = subprocess.run([driver], input="\n".join(lines) + "\n", capture_output=True, text=True, check=True)
    rows = [l.split() for l in out.stdout.splitlines()]
    per = {"policy": 2, "student": 2, "gate": 3, "selector": 2}[kind]
    if len(rows) != per * len(expected):
        fail(f"{path}: the driver printed {len(rows)} lines, expected {per * len(expected)}")
    worst = Worst()
    for i, (where, step) in enumerate(expected):
        got = {r[0]: [float(v) for v in r[1:]] for r in rows[per * i:per * (i + 1)]}
        if kind == "selector":
            if got["whole"] != [1.0]:
                fail(f"{where}: the C selector says it has not seen a whole window")
            worst.check("probs", got["probs"], step["probs"], where)
            continue
        worst.check("action", got["action"], step["action"], where)
        worst.check("joint_target", got["target"], targets(got["action"]), where)
        if kind == "gate":
            worst.check("weights", got["weights"], step["gate_weights"], where)
    worst.report(f"{os.path.basename(path)} (cc {' '.join(flags)})")


def main(argv):
    if len(argv) < 4 or argv[0] not in ("onnx", "c") or argv[1] not in ("policy", "student", "gate", "selector"):
        fail(__doc__.splitlines()[2])
    fmt, kind, path, record = argv[:4]
    opts = dict(zip(argv[4::2], argv[5::2]))
    header, eps = episodes(read_stream(record))
    targets = None
    if kind != "selector":
        targets = targets_reference(opts["--source"], opts["--sim-header"])
    (check_onnx if fmt == "onnx" else check_c)(kind, path, header, eps, targets)


if __name__ == "__main__":
    main(sys.argv[1:])
