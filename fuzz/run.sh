#!/usr/bin/env bash
# Run a libFuzzer binary for a fixed time on a seed corpus (CORPUS_DIR, default fuzz/corpus), with a dictionary when a
# fourth argument names one; print the summary.
set -euo pipefail
bin=$1
seconds=${2:-600}
here=$(cd "$(dirname "$0")" && pwd)
corpus=${3:-$here/corpus}
dict=${4:+-dict=$4}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
find "$corpus" -maxdepth 1 -type f -exec cp {} "$work"/ \;
"$bin" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -print_final_stats=1 $dict "$work" 2>&1 | tee "$work.log" | grep -E "^#[0-9]+.*(DONE|pulse)|stat::number_of_executed_units|stat::peak_rss|ERROR" || true
if grep -q "ERROR: " "$work.log"; then echo "fuzz: crash found (see output above)"; exit 1; fi
grep -E "stat::number_of_executed_units" "$work.log" | sed 's/^/fuzz: /'
