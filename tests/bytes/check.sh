#!/usr/bin/env bash
# Byte check for refactors: runs short, seeded jobs through every stream the programs write and prints one
# SHA-256 per output. `record DIR` keeps the hashes in DIR/hashes.txt; `compare DIR` runs again and diffs.
# Outputs that hold timings (the training log's samples_per_second and time_* fields) are hashed without them;
# PNG previews are hashed both as files and as decoded pixels, so a change of compression alone is told apart.
# Streams (msgpack or JSON Lines: terrain, trajectory, rollout, training log) are hashed as their records: the end
# record set aside, once it is checked to count the records before it (a stream that ends without it fails the
# check unless its header's version is older than the end record's), and the header without its `version'; so a
# reference recorded by programs from before the end record (and their older versions) still compares, record by
# record.
# Each stream's format, version and records are listed in DIR/streams.txt (not compared).
set -euo pipefail

usage() { echo "usage: $0 record|compare DIR  (PATH must hold the programs, e.g. build/bin)" >&2; exit 2; }
[ $# -eq 2 ] || usage
mode=$1 dir=$2
[ "$mode" = record ] || [ "$mode" = compare ] || usage
here=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"

# The pixels of a PNG (8-bit, any filter), hashed: what a preview shows, whatever its deflate blocks.
png_pixels() {
  python3 - "$1" <<'PY'
import hashlib, struct, sys, zlib
data = open(sys.argv[1], 'rb').read()
assert data[:8] == b'\x89PNG\r\n\x1a\n'
pos, idat, ihdr = 8, b'', None
while pos < len(data):
    n, kind = struct.unpack('>I4s', data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b'IHDR': ihdr = struct.unpack('>IIBBBBB', body)
    if kind == b'IDAT': idat += body
    pos += 12 + n
w, h, depth, colour = ihdr[:4]
bpp = {0: 1, 2: 3, 4: 2, 6: 4}[colour] * depth // 8
raw, stride, prev, out = zlib.decompress(idat), w * bpp, bytearray(w * bpp), bytearray()
for y in range(h):
    f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    out += line; prev = line
print(hashlib.sha256(bytes(ihdr[:4]).hex().encode() + bytes(out)).hexdigest())
PY
}

# A stream as this check hashes it: "SHA256 SIZE" of its header without `version' and its records without the end
# record, after checking that record's count; any other file as it is. The second line: format, version, records.
stream_hash() {
  /usr/bin/python3 - "$1" <<'PY'
import hashlib, json, re, sys
import msgpack  # Debian python3-msgpack
# The first minor version with the end record, per stream format (docs/formats.md, "The end record").
STREAMS = {"wheely.terrain": 2, "wheely.trajectory": 1, "wheely.actions": 2, "wheely.rollout": 3, "wheely.trainlog": 1}
path = sys.argv[1]
data = open(path, "rb").read()

def done(content, info):
    print(hashlib.sha256(content).hexdigest(), len(content))
    print(info)
    sys.exit(0)

def older(version, fmt):  # a version from before the end record
    major, minor = (int(x) for x in version.split("."))
    return major == 1 and minor < STREAMS[fmt]

def check_end(objects, fmt, version):  # the records without the end record
    if objects and isinstance(objects[-1], dict) and "end_of_stream" in objects[-1]:
        end = objects[-1]
        if end != {"end_of_stream": True, "records": len(objects) - 1}:
            sys.exit(f"{path}: end record {end} does not count the {len(objects) - 1} records before it")
        return len(objects) - 1, "end record right"
    if not older(version, fmt):
        sys.exit(f"{path}: {fmt} {version} ends without its end record")
    return len(objects), "no end record (older version)"

if data[:1] == b"{":
    lines = data.split(b"\n")
    head = json.loads(lines[0])
    if not isinstance(head, dict) or head.get("format") not in STREAMS or lines[-1] != b"":
        done(data, "not a stream")
    lines = lines[:-1]
    n, said = check_end([json.loads(l) for l in lines[1:]], head["format"], head["version"])
    header = re.sub(rb'"version":"[0-9]+[.][0-9]+",', b"", lines[0], count=1)
    done(b"\n".join([header] + lines[1:1 + n]) + b"\n", f'{head["format"]} {head["version"]} {n} records, {said}')

u = msgpack.Unpacker(raw=False, strict_map_key=False)
u.feed(data)
objects, ends = [], []
try:
    for o in u:
        objects.append(o)
        ends.append(u.tell())
except Exception:
    done(data, "not a stream")
head = objects[0] if objects else None
if not isinstance(head, dict) or head.get("format") not in STREAMS or ends[-1] != len(data):
    done(data, "not a stream")
n, said = check_end(objects[1:], head["format"], head["version"])
header = bytearray(data[:ends[0]])
at = header.index(b"\xa7version")  # the key, then its value: a fixstr
cut = 8 + 1 + (header[at + 8] & 0x1F)
del header[at:at + cut]
if 0x80 <= header[0] <= 0x8F: header[0] -= 1  # one entry fewer (fixmap, or map 16)
elif header[0] == 0xDE: header[1:3] = (int.from_bytes(header[1:3], "big") - 1).to_bytes(2, "big")
else: sys.exit(f"{path}: header is not a map")
done(bytes(header) + data[ends[0]:ends[n]], f'{head["format"]} {head["version"]} {n} records, {said}')
PY
}

# Terrain: a flat grid, a stairs grid with its preview, a rough grid (seeded noise), a course.
terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 -o flat.terrain
terrain-gen --type flat --rows 1 --cols 2 --tile-size 3 --json -o flat.terrain.jsonl
terrain-gen --type stairs --direction up --rows 2 --cols 2 --tile-size 4 -o stairs.terrain --preview stairs.png
terrain-gen --type rough --direction down --rows 2 --cols 1 --tile-size 4 --seed 7 -o rough.terrain --preview rough.png
terrain-gen --course flat@4,stairs-up:6,slope-down:8 --course-width 4 -o course.terrain --preview course.png

# Simulation: hold and drive on a terrain tile (msgpack and JSON), a replay of a JSON trajectory, a pipe.
wheely-sim --mode hold --terrain stairs.terrain --tile 1 --duration 1 -o hold.trajectory
wheely-sim --mode drive --terrain rough.terrain --spawn random --seed 3 --duration 1.5 --json -o drive.trajectory.jsonl
wheely-sim --mode replay --actions drive.trajectory.jsonl --terrain rough.terrain --spawn random --seed 3 --json \
  -o replay.trajectory.jsonl
python3 -c '
import json
print(json.dumps({"format": "wheely.actions", "version": "1.0"}))
for k in range(40): print(json.dumps({"action": [((k * 7 + j) % 11 - 5) / 10 for j in range(16)]}))
' > actions.jsonl
wheely-sim --mode pipe --json < actions.jsonl > pipe.trajectory.jsonl

# Rollouts: the shipped flat policy on a small grid, and the hand-written gait, both with history windows.
rollout --policy "$here/share/policies/flat.policy" --terrain flat.terrain --episodes-per-tile 2 --episode-length 4 \
  --threads 2 --history-every 2 --history 1 -o flat.rollout
rollout --policy "$here/share/policies/flat.policy" --terrain course.terrain --episode-length 3 --summary-only --json \
  -o course.rollout.jsonl
rollout --controller bezier --terrain stairs.terrain --tiles 0 --episode-length 2 --json -o bezier.rollout.jsonl

# Training: a few iterations with few robots: a JSON log (timings dropped) and its policy; then a run that writes
# checkpoints and no log (a checkpoint records the log's length, which the timings' digits would change), and
# a resume from its checkpoint.
ppo-train --terrain flat.terrain --iterations 3 --num-envs 8 --steps-per-env 16 --threads 2 --seed 5 --json \
  --log train.log.jsonl -o train.policy 2> train.stderr
jq -c 'del(.samples_per_second, .time_physics, .time_inference, .time_learning, .time_total, .time_communication)' \
  train.log.jsonl > train.log.notimes.jsonl
grep -v 'samples/s' train.stderr > train.stderr.notimes || true
rm train.log.jsonl train.stderr
ppo-train --terrain flat.terrain --iterations 3 --num-envs 8 --steps-per-env 16 --threads 2 --seed 5 \
  --checkpoint train.checkpoint --checkpoint-every 2 -o checkpointed.policy 2> /dev/null
ppo-train --terrain flat.terrain --iterations 4 --num-envs 8 --steps-per-env 16 --threads 2 --seed 5 \
  --resume train.checkpoint -o resumed.policy 2> /dev/null

: > hashes.txt
: > streams.txt
for f in $(ls | sort); do
  case $f in hashes.txt|streams.txt) continue ;; esac
  case $f in
    *.png) echo "$(sha256sum < "$f" | cut -c1-64) $(stat -c %s "$f") $f" >> hashes.txt
      echo "$(png_pixels "$f") pixels $f" >> hashes.txt ;;
    *) { read -r hash size; read -r info; } < <(stream_hash "$f") || { echo "bytes: $f: bad stream" >&2; exit 1; }
      echo "$hash $size $f" >> hashes.txt
      [ "$info" = "not a stream" ] || echo "$f: $info" >> streams.txt ;;
  esac
done

if [ "$mode" = record ]; then
  mkdir -p "$dir"
  cp hashes.txt "$dir/hashes.txt"
  cp streams.txt "$dir/streams.txt"
  cat hashes.txt
else
  if [ -e "$dir/streams.txt" ] && ! cmp -s "$dir/streams.txt" streams.txt; then
    echo "streams (not compared: versions and end records; < reference, > now):"
    diff "$dir/streams.txt" streams.txt || true
  fi
  if diff "$dir/hashes.txt" hashes.txt; then echo "bytes: identical ($(wc -l < hashes.txt) hashes)"; else
    echo "bytes: differ (lines above: < reference, > now)"; exit 1; fi
fi
