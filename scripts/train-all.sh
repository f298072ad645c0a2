#!/usr/bin/env bash
# Reproduces every shipped policy and the terrain selector from scratch with the recipes in share/policies/*.md, in
# the order they depend on each other: flat and the climber (stage stairs-up, shipped as climber.policy) from random
# networks; the descent experts fine-tuned from the climber; flat and slope-down fine-tuned again under harder
# randomisation (flat-dr, slope-down-dr: flat.md, slope-down.md); the climbing specialists fine-tuned from the
# climber past Table II (stairs-past and stairs-home, then faster: stairs-fast and stairs-fast-past; slope-past:
# stairs-up.md, slope-up.md), and from slope-past the rough-slope one (rough-past, then rough-steep: rough-up.md);
# the generalist fine-tuned from the climber on all seven kinds, first on their plain grids with rsl_rl's settings
# (generalist-plain: the one shipped until 2026-12-18, whose histories the selector was fitted on), then with today's
# settings on their plain grids, junction tiles and levels past the table (generalist: shipped since, generalist.md);
# the selector fitted on histories of the nine
# products, on single-kind tiles, junction tiles and the ascents past Table II (scripts/fit-selector.sh,
# terrain-selector.md). The stages before 2026-12-17 were trained with rsl_rl's value
# clip and learning-rate ceiling (1e-2), which share/configs/expert.toml has dropped since (docs/experts.md,
# "Seeds"): those stages pass them back; the randomisation and past-the-table stages use today's file.
# Resumable: run it again after an interruption and every training stage continues from its checkpoint
# (finished stages are kept; an interrupted selector stage keeps the histories it has and fits again).
# Usage: scripts/train-all.sh BUILD_DIR OUT_DIR
# Writes OUT_DIR/STAGE/ (each stage's run: command.txt, logs, evaluations) and OUT_DIR/policies/, laid out like
# share/policies/ (the seven kinds' names, climber.policy, generalist.policy, terrain.selector).
# Wall time, run end to end in one go on 2 cores (`AMD EPYC`, 2026-12-17, the build of 74b0041, 36.8 M samples):
# 4,967 s (83 min): flat 402 s, stairs-up 2,504 s, stairs-down 302 s, rough-down 347 s, slope-down 200 s, the
# generalist 853 s, the selector 418 s (each stage's command.txt; evaluations between the stages make up the rest),
# with one build sharing the cores for about 15 minutes of the stairs-up stage; that run predates the two
# randomisation stages, which took 258 s and 252 s when run by hand (flat.md, slope-down.md), and the two past-the-table
# stages (2026-12-17: 1,328 s, 112 s and 239 s of loop time, stairs-up.md, slope-up.md). What it made, against the shipped
# files: docs/experts.md, "Reproducing every shipped policy". The same commands on another machine or thread count
# train equivalent policies, not the same bytes (ppo-train(1): same seed, settings and threads give the same
# bytes; the shipped climber, climber.policy, was trained in three stretches across three builds, climber.md), and the
# stairs-up stage varies with the seed most (docs/experts.md).
set -euo pipefail
export EXTRA="--clipped-value-loss true --lr-max 1e-2"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
BUILD="$(cd "${1:?build dir}" && pwd)"; OUT="${2:?output dir}"
mkdir -p "$OUT"
# Every stage runs from the tree's root with OUT relative to it, so the shipped files' logs record relative paths.
OUT="$(realpath -m --relative-to="$ROOT" "$OUT")"
cd "$ROOT"
stage() {  # stage NAME: skipped when OUT/NAME/done exists
  [ -f "$OUT/$1/done" ] && { echo "train-all: $1 already trained"; return 1; }
  echo "train-all: $1 ($(date -u +%T))"
  return 0
}
finish() { touch "$OUT/$1/done"; }

if stage flat; then "$ROOT/scripts/train-kinds.sh" "$BUILD" flat 300 "$OUT/flat" 1; finish flat; fi
# The randomisation fine-tunes (today's settings, so no EXTRA of rsl_rl's): wider friction and heavier loads than
# the evaluation's, for flat ground; slippery ground alone, for slopes down (flat.md, slope-down.md).
if stage flat-dr; then
  INIT_POLICY="$OUT/flat/expert.policy" CRITIC_WARMUP=10 EXTRA="--friction-min 0.15 --friction-max 1.25 --added-mass-max 2.0" \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" flat 200 "$OUT/flat-dr" 1
  finish flat-dr
fi
if stage stairs-up; then "$ROOT/scripts/train-kinds.sh" "$BUILD" stairs-up 1493 "$OUT/stairs-up" 1; finish stairs-up; fi
base="$OUT/stairs-up/expert.policy"
for job in "stairs-down 200" "rough-down 250" "slope-down 150"; do
  set -- $job
  if stage "$1"; then
    INIT_POLICY="$base" CRITIC_WARMUP=10 "$ROOT/scripts/train-kinds.sh" "$BUILD" "$1" "$2" "$OUT/$1" 1
    finish "$1"
  fi
done
if stage slope-down-dr; then
  INIT_POLICY="$OUT/slope-down/expert.policy" CRITIC_WARMUP=10 EXTRA="--friction-min 0.2 --friction-max 0.7 --added-mass-max 2.0" \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" slope-down 200 "$OUT/slope-down-dr" 1
  finish slope-down-dr
fi
# The climbing specialists past Table II (today's settings): stairs up on the twenty levels of extended.csv, and
# smooth slopes up on Table II, its junction tiles and the ten levels past it (stairs-up.md, slope-up.md).
if stage stairs-past; then
  INIT_POLICY="$base" CRITIC_WARMUP=10 EXTRA="" EVAL_EPISODES=5 LEVELS=share/terrains/extended.csv ROWS=20 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" stairs-up 1000 "$OUT/stairs-past" 1
  finish stairs-past
fi
if stage stairs-home; then  # back on Table II's steps, which the thousand iterations past it partly forgot
  INIT_POLICY="$OUT/stairs-past/expert.policy" CRITIC_WARMUP=10 EXTRA="" EVAL_EPISODES=5 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" stairs-up 100 "$OUT/stairs-home" 1
  finish stairs-home
fi
# Faster on stairs (stairs-up.md): 1,200 iterations on Table II's stairs with four times the progress term and the
# fall's cost in proportion, then 300 of the same with half the robots past the table again; seed 3, the shipped
# file's (seed 1: 1.20 m/s but higher steps past the table; stairs-up.md).
fast_weights="--reward-progress 8 --reward-termination -40"
if stage stairs-fast; then
  INIT_POLICY="$OUT/stairs-home/expert.policy" CRITIC_WARMUP=10 EXTRA="$fast_weights" \
    EVAL_EPISODES=2 "$ROOT/scripts/train-kinds.sh" "$BUILD" stairs-up 1200 "$OUT/stairs-fast" 3
  finish stairs-fast
fi
if stage stairs-fast-past; then
  INIT_POLICY="$OUT/stairs-fast/expert.policy" CRITIC_WARMUP=10 EXTRA="$fast_weights" \
    EVAL_EPISODES=2 PAST=1 "$ROOT/scripts/train-kinds.sh" "$BUILD" stairs-up 300 "$OUT/stairs-fast-past" 3
  finish stairs-fast-past
fi
if stage slope-past; then
  INIT_POLICY="$base" CRITIC_WARMUP=10 EXTRA="" EVAL_EPISODES=5 PAST=1 JUNCTIONS=1 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" slope-up 100 "$OUT/slope-past" 1
  finish slope-past
fi
if stage rough-past; then  # the same recipe on rough slopes up, from the smooth-slope specialist, seed 2 (rough-up.md)
  INIT_POLICY="$OUT/slope-past/expert.policy" CRITIC_WARMUP=10 EXTRA="" EVAL_EPISODES=5 PAST=1 JUNCTIONS=1 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" rough-up 50 "$OUT/rough-past" 2
  finish rough-past
fi
if stage rough-steep; then  # on from it at a fifth of the learning-rate ceiling, seed 1: steeper rough slopes (rough-up.md)
  INIT_POLICY="$OUT/rough-past/expert.policy" CRITIC_WARMUP=10 EXTRA="--lr-max 2e-4" EVAL_EPISODES=2 PAST=1 JUNCTIONS=1 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" rough-up 100 "$OUT/rough-steep" 1
  finish rough-steep
fi
if stage generalist-plain; then  # the generalist shipped until 2026-12-18, one of the selector's drivers
  INIT_POLICY="$base" CRITIC_WARMUP=10 EVAL_EPISODES=5 "$ROOT/scripts/train-kinds.sh" "$BUILD" all 600 "$OUT/generalist-plain" 1
  finish generalist-plain
fi
if stage generalist; then  # the shipped generalist: today's settings, the specialists' grids, seed 3 (generalist.md)
  INIT_POLICY="$base" CRITIC_WARMUP=10 EXTRA="" EVAL_EPISODES=5 PAST=1 JUNCTIONS=1 \
    "$ROOT/scripts/train-kinds.sh" "$BUILD" all 600 "$OUT/generalist" 3
  finish generalist
fi
if stage selector; then
  PATH="$BUILD/bin:$PATH" JUNCTIONS=1 PAST=1 EPISODES=4 FIT_SEED=1 FIT_ARGS="--model conv --conv-channels 64 --conv-hidden 64 --patience 12" \
    "$ROOT/scripts/fit-selector.sh" "$OUT/selector" "$OUT/flat-dr/expert.policy" "$OUT/stairs-home/expert.policy" \
    "$OUT/stairs-down/expert.policy" "$OUT/slope-past/expert.policy" "$OUT/slope-down-dr/expert.policy" \
    "$OUT/stairs-up/expert.policy" "$OUT/rough-past/expert.policy" "$OUT/rough-down/expert.policy" \
    "$OUT/generalist-plain/expert.policy"
  finish selector
fi
# The shipped layout: each kind's expert under its name, the generalist and the selector.
mkdir -p "$OUT/policies"
for k in stairs-down rough-down generalist; do
  cp "$OUT/$k/expert.policy" "$OUT/policies/$k.policy"
done
cp "$OUT/stairs-up/expert.policy" "$OUT/policies/climber.policy"
cp "$OUT/rough-steep/expert.policy" "$OUT/policies/rough-up.policy"
cp "$OUT/stairs-fast-past/expert.policy" "$OUT/policies/stairs-up.policy"
cp "$OUT/slope-past/expert.policy" "$OUT/policies/slope-up.policy"
cp "$OUT/flat-dr/expert.policy" "$OUT/policies/flat.policy"
cp "$OUT/slope-down-dr/expert.policy" "$OUT/policies/slope-down.policy"
cp "$OUT/selector/terrain.selector" "$OUT/policies/terrain.selector"
echo "train-all: every policy and the selector in $OUT/policies/"
