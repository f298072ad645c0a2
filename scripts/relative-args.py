#!/usr/bin/python3
"""The args a shipped file's header records, checked for absolute paths or rewritten with relative ones.

Usage: scripts/relative-args.py check FILE...
       scripts/relative-args.py rewrite --map [KEY:]PREFIX=REPLACEMENT... FILE...

A FILE is a policy, gate or selector (one msgpack map), a msgpack stream (a training log: the header, then records) or
JSON Lines (the header is the first line); a NAME=PATH string (--expert, --gate-expert) counts by its PATH. `check`
prints every string of the header's args that is an absolute path (FILE: args.KEY: PATH) and exits 1 when there is
one. `rewrite` replaces the PREFIX of each args string that starts with it by REPLACEMENT (the longest PREFIX first;
KEY: only in that option's value), in place and atomically; every byte outside the args value stays as it was, and it
refuses (exit 1, the file untouched) when a path would stay absolute, when a map matches nothing, or when the
rewritten file does not read back as the old one with only the args changed. A run made with absolute paths
(scripts/train-kinds.sh DIR given as /...) is shipped after `rewrite --map /path/of/the/tree/= --map
/path/of/DIR/=DIR/`."""
import json
import os
import re
import sys

import msgpack  # Debian python3-msgpack


# A NAME=PATH value (--expert, --gate-expert, --distill-expert): the name, then the path.
NAMED_PATH = re.compile(r"^([A-Za-z0-9_.-]+=)(.*)$", re.S)


def split_named(value):
    """(name and '=', path) of a NAME=PATH value, ('', value) of any other."""
    m = NAMED_PATH.match(value)
    return (m.group(1), m.group(2)) if m else ("", value)


def is_absolute(value):
    return isinstance(value, str) and split_named(value)[1].startswith("/")


def strings(args):
    """(key, value) for every string of an args map, list items included."""
    for key, value in args.items():
        for v in value if isinstance(value, list) else [value]:
            yield key, v


def load(path):
    """(kind, data, header, start, end): the file's bytes and header, and where its args value lies in them (for
    JSON Lines: in the first line)."""
    data = open(path, "rb").read()
    if data[:1] == b"{":
        line = data.split(b"\n", 1)[0]
        return "jsonl", data, json.loads(line), 0, len(line)
    unpacker = msgpack.Unpacker(raw=False, strict_map_key=False, max_buffer_size=len(data) + 1)
    unpacker.feed(data)
    header, start, end = {}, None, None
    for _ in range(unpacker.read_map_header()):
        key = unpacker.unpack()
        at = unpacker.tell()
        header[key] = unpacker.unpack()
        if key == "args":
            start, end = at, unpacker.tell()
    if start is None:
        raise SystemExit(f"{path}: the header has no args")
    return "msgpack", data, header, start, end


def objects(kind, data):
    """Every object of the file, decoded."""
    if kind == "jsonl":
        return [json.loads(line) for line in data.split(b"\n") if line.strip()]
    unpacker = msgpack.Unpacker(raw=False, strict_map_key=False, max_buffer_size=len(data) + 1)
    unpacker.feed(data)
    return list(unpacker)


def check(paths):
    found = 0
    for path in paths:
        for key, value in strings(load(path)[2]["args"]):
            if is_absolute(value):
                print(f"{path}: args.{key}: {value}")
                found += 1
    return 1 if found else 0


def parse_map(text):
    """'[KEY:]PREFIX=REPLACEMENT' as (key or None, prefix, replacement)."""
    prefix, eq, replacement = text.partition("=")
    key = None
    if ":" in prefix and not prefix.startswith("/"):
        key, _, prefix = prefix.partition(":")
    if not eq or not prefix:
        raise SystemExit(f"--map '{text}': expected [KEY:]PREFIX=REPLACEMENT")
    return key, prefix, replacement


def relative(key, value, maps, used):
    if not isinstance(value, str):
        return value
    name, path = split_named(value)
    for i, (only, prefix, replacement) in enumerate(maps):
        if (only is None or only == key) and path.startswith(prefix):
            used.add(i)
            return name + replacement + path[len(prefix):]
    return value


def rewrite(maps, paths):
    maps = sorted(maps, key=lambda m: (m[0] is None, -len(m[1])))  # a key's own map, then the longest prefix
    for path in paths:
        kind, data, header, start, end = load(path)
        used = set()
        args = {k: [relative(k, x, maps, used) for x in v] if isinstance(v, list) else relative(k, v, maps, used)
                for k, v in header["args"].items()}
        left = [f"args.{k}: {v}" for k, v in strings(args) if is_absolute(v)]
        if left:
            raise SystemExit(f"{path}: still absolute after the maps: " + "; ".join(left))
        if not used:
            raise SystemExit(f"{path}: no --map matched its args")
        if kind == "jsonl":
            line = data[start:end].decode()
            for k, v in strings(header["args"]):
                new = relative(k, v, maps, set())
                if new != v:
                    line = line.replace(json.dumps(v), json.dumps(new), 1)
            out = line.encode() + data[end:]
        else:
            if msgpack.packb(header["args"], use_bin_type=True) != data[start:end]:
                raise SystemExit(f"{path}: its args are not packed as this script packs them; nothing rewritten")
            out = data[:start] + msgpack.packb(args, use_bin_type=True) + data[end:]
        old, new = objects(kind, data), objects(kind, out)
        expected = dict(old[0], args=args)
        if new[0] != expected or list(new[0]) != list(old[0]) or new[1:] != old[1:]:
            raise SystemExit(f"{path}: the rewritten file does not read back as the old one with new args; nothing "
                             "rewritten")
        tmp = f"{path}.tmp.{os.getpid()}"
        with open(tmp, "wb") as f:
            f.write(out)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        print(f"{path}: {sum(1 for a, b in zip(strings(header['args']), strings(args)) if a != b)} args made relative")


def main(argv):
    if len(argv) >= 2 and argv[0] == "check":
        return check(argv[1:])
    if len(argv) >= 2 and argv[0] == "rewrite":
        maps, paths, rest = [], [], argv[1:]
        while rest:
            if rest[0] == "--map" and len(rest) >= 2:
                maps.append(parse_map(rest[1]))
                rest = rest[2:]
            else:
                paths.append(rest.pop(0))
        if maps and paths:
            rewrite(maps, paths)
            return 0
    print(__doc__.split("\n\n")[1], file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
