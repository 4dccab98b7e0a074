#!/usr/bin/env bash
# The offline analyses on a 50-participant study: 50 sessions of the paper's protocol (the
# default study: 2 baseline, 2 assisted, 1 unassisted, 5 min practice, 3 evaluation trials =
# 450 trials) recorded by the process set, then timed: reading every recording into Arrow
# tables (MB/s), `zcoach metrics` over all 50 files, `zcoach study report`.
#
# usage: scripts/bench_study.sh [DIR]   (release binaries in target/release; DIR keeps the
#        recordings between runs, default /tmp/zcoach-bench-study)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-/tmp/zcoach-bench-study}"
z=target/release/zcoach
mkdir -p "$dir"
for i in $(seq -w 1 50); do
  [ -f "$dir/P-$i-bench.mcap" ] && continue
  "$z" up --participant "P-$i" --session bench --out "$dir" >/dev/null 2>&1
done
files=("$dir"/P-*-bench.mcap)
bytes=$(cat "${files[@]}" | wc -c)
echo "recordings: ${#files[@]} files, $((bytes / 1000000)) MB"
t() { local s e; s=$(date +%s.%N); "$@" >/dev/null; e=$(date +%s.%N); echo "$e - $s" | bc; }
secs=$(t "$z" mcap tables "${files[@]}")
echo "read into Arrow tables: $secs s, $(echo "$bytes / $secs / 1000000" | bc) MB/s"
secs=$(t "$z" metrics --json "${files[@]}")
trials=$("$z" metrics --json "${files[@]}" | python3 -c 'import json,sys; print(sum(len(f["trials"]) for f in json.load(sys.stdin)))')
echo "zcoach metrics: $trials trials in $secs s"
secs=$(t "$z" study report "$dir")
echo "zcoach study report: $secs s"
