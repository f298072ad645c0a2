#!/usr/bin/env bash
# Sourced by the bench scripts: kind_flags KIND prints terrain-gen's flags for one of the seven terrain kinds
# (flat, stairs-up, ..., rough-down), or exits 2 naming the unknown kind.
kind_flags() {
  case "$1" in
    flat) echo "--type flat" ;;
    stairs-up|stairs-down|slope-up|slope-down|rough-up|rough-down) echo "--type ${1%-*} --direction ${1##*-}" ;;
    *) echo "$(basename "$0"): unknown kind '$1'" >&2; exit 2 ;;
  esac
}

# The ascending kinds, the ones with levels past Table II (share/terrains/beyond.csv, extended.csv's 11-20).
ASCENDING=(stairs-up slope-up rough-up)

# other_kinds KIND prints the six other kinds as a comma list, for terrain-gen --approach.
other_kinds() {
  printf '%s\n' flat stairs-up stairs-down slope-up slope-down rough-up rough-down | grep -vx "$1" | paste -sd,
}
