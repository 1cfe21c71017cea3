#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Pipeline A's speed on the ten raw KITTI scans side by side with Patchwork++ (issue 25 item 8):
# ROUNDS rounds, each timing Patchwork++ (its estimateGround, REPEAT calls a scan), then
# `vkterrain bench scans` with the default real model on the CPU path (one thread, then the
# default: one a hardware thread) and on Vulkan (REPEAT passes over the ten scans, one warmed
# classifier); per round the median per scan of each and the ratios to Patchwork++'s (one
# thread), so that load changes between rounds do not enter a ratio.
#   bash perf/real_terrain_speed.sh [BUILD_DIR] [REPEAT] [ROUNDS]   -> Markdown on stdout
# PWPP_DRIVER=path reuses a Patchwork++ driver built before (../shared/peers/build-patchworkpp.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
repeat=${2:-5}
rounds=${3:-3}
source perf/real_common.sh
real_setup real_terrain_speed kitti_raw_10 "$build"
raw=$data/kitti_raw_10
median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
bench() {  # backend [flags] -> median ms per scan
  "$vkt" bench scans "$raw"/*.bin --repeat "$repeat" --backend "$@" --json 2>/dev/null |
    python3 -c "import json, sys; print(json.load(sys.stdin)['per_scan_ms']['median'])"
}
echo "tree $(git rev-parse --short HEAD), $(date -u +%F), load $(cut -d' ' -f1-3 /proc/loadavg), $("$vkt" devices --json 2>/dev/null | python3 -c "import json, sys; d = json.load(sys.stdin); print(d['devices'][0]['name'])" 2>/dev/null || echo lavapipe)"
echo
threads=$(nproc)
echo "| round | Patchwork++ median ms | CPU path, 1 thread, median ms | CPU 1 thread / Patchwork++ | CPU path, $threads threads (default), median ms | CPU default / Patchwork++ | Vulkan median ms | Vulkan / Patchwork++ | load |"
echo "|---|---|---|---|---|---|---|---|---|"
for r in $(seq "$rounds"); do
  p=$("$pwpp" --reps "$repeat" "$raw"/*.bin 2>/dev/null | awk 'NF >= 6 {print $6}' | median)
  c1=$(bench cpu --cpu-threads 1)
  c=$(bench cpu)
  v=$(bench vulkan)
  awk -v r="$r" -v p="$p" -v c1="$c1" -v c="$c" -v v="$v" -v l="$(cut -d' ' -f1 /proc/loadavg)" \
    'BEGIN {printf "| %d | %.2f | %.2f | %.2fx | %.2f | %.2fx | %.2f | %.2fx | %s |\n", r, p, c1, c1 / p, c, c / p, v, v / p, l}'
done
