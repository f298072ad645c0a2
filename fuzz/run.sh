#!/usr/bin/env bash
# Run a libFuzzer binary for a fixed time on a seed corpus of real streams; print the summary line.
set -euo pipefail
bin=$1
seconds=${2:-600}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here"/corpus/* "$work"/ 2>/dev/null || true
"$bin" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -print_final_stats=1 "$work" 2>&1 | tee "$work.log" | grep -E "^#[0-9]+.*(DONE|pulse)|stat::number_of_executed_units|stat::peak_rss|ERROR" || true
if grep -q "ERROR: " "$work.log"; then echo "fuzz: crash found (see output above)"; exit 1; fi
grep -E "stat::number_of_executed_units" "$work.log" | sed 's/^/fuzz: /'
