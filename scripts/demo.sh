#!/usr/bin/env bash
# The main job on shipped defaults: as much of the pipeline as exists, end to end, into out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/demo
mkdir -p "$out"
have() { command -v "$1" >/dev/null 2>&1; }
step() { printf '\n== %s\n' "$*" >&2; }

step "terrain-gen: the paper's 10-level stairs grid (up), 10 x 20 tiles of 10 m, with a preview"
terrain-gen --type stairs --direction up --seed 1 -o "$out/stairs-up.mp" --preview "$out/stairs-up.png"
terrain-gen --type rough --direction up --rows 10 --cols 2 --seed 1 -o "$out/rough-up.mp" --preview "$out/rough-up.png"
terrain-gen --course "flat@3,stairs-up:6,slope-down:8,rough-up:3,flat@2" --seed 1 -o "$out/course.mp" --preview "$out/course.png"
terrain-gen --type stairs --direction up --rows 1 --cols 1 --first-level 6 --json | head -c 400 >&2; echo >&2

if have wheely-sim; then
  step "wheely-sim: Wheely drives straight at 10 rad/s on a flat tile for 5 s"
  terrain-gen --type flat --rows 1 --cols 1 -o "$out/flat.mp"
  wheely-sim --terrain "$out/flat.mp" --drive 10 --duration 5 --seed 1 -o "$out/drive.mp"
  wheely-sim --terrain "$out/flat.mp" --drive 10 --duration 5 --seed 1 --json | tail -n 1 >&2
fi

step "done: outputs in $out/"
ls -l "$out" >&2
