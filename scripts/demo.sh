#!/usr/bin/env bash
# The main job on shipped defaults: the whole pipeline that exists, end to end, into out/demo/ (about a minute).
set -euo pipefail
cd "$(dirname "$0")/.."
out=out/demo
mkdir -p "$out"
have() { command -v "$1" >/dev/null 2>&1; }
step() { printf '\n== %s\n' "$*" >&2; }

step "terrain-gen: the paper's grids (10 levels of Table II) and a mixed course, with previews"
terrain-gen --type stairs --direction up --seed 1 -o "$out/stairs-up.mp" --preview "$out/stairs-up.png"
terrain-gen --type rough --direction up --cols 2 --seed 1 -o "$out/rough-up.mp" --preview "$out/rough-up.png"
terrain-gen --course "flat@3,stairs-up:6,slope-down:8,rough-up:3,flat@2" --seed 1 -o "$out/course.mp" --preview "$out/course.png"

step "wheely-sim: Wheely drives straight at 10 rad/s on a flat tile for 5 s"
terrain-gen --type flat --rows 1 --cols 1 -o "$out/flat.mp"
wheely-sim --terrain "$out/flat.mp" --mode drive --wheel-speed 10 --duration 5 -o "$out/drive.mp"
wheely-sim --terrain "$out/flat.mp" --mode drive --wheel-speed 10 --duration 5 --json | tail -n 1 | cut -c1-300 >&2

if have rollout && have metrics; then
  step "rollout | metrics: the Bezier-gait baseline on stairs levels 1-6 (20 s episodes), success by level"
  terrain-gen --type stairs --direction up --rows 6 --cols 2 -o "$out/stairs-6.mp"
  rollout --controller bezier --terrain "$out/stairs-6.mp" --episode-length 20 --summary-only -o "$out/bezier.mp"
  metrics success "$out/bezier.mp" --plot "$out/bezier-success.png" >&2
  metrics episodes --by controller,terrain "$out/bezier.mp" >&2
fi

if have rollout && have metrics && [ -f share/policies/flat.policy ]; then
  step "rollout | metrics: the shipped flat-ground expert (share/policies/flat.md) from 40 random spawn points"
  terrain-gen --type flat --rows 10 --cols 2 --seed 1001 -o "$out/flat-eval.mp"
  rollout --policy share/policies/flat.policy --terrain "$out/flat-eval.mp" --episodes-per-tile 2 --seed 7 \
    --summary-only -o "$out/flat-expert.mp"
  metrics success --by controller,terrain "$out/flat-expert.mp" >&2
  metrics episodes --by controller,terrain "$out/flat-expert.mp" >&2
fi

if have ppo-train; then
  step "ppo-train: a short PPO run on a small flat grid (the shipped experts take longer: see docs/)"
  terrain-gen --type flat --rows 1 --cols 4 --tile-size 4 -o "$out/flat-small.mp"
  ppo-train --config share/configs/expert.toml -t "$out/flat-small.mp" -o "$out/demo.policy" \
    -l "$out/demo-train.mp" -n 5 --num-envs 32 --episode-length 20 --seed 1
  metrics curve "$out/demo-train.mp" >&2
fi

step "done: outputs in $out/"
ls -l "$out" >&2
