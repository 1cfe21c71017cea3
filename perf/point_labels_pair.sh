#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The point-label step before and after a change, side by side with Patchwork++ (issue 26 item
# 2): per round Patchwork++, then `vkterrain bench scans --point-labels --backend cpu` of each
# binary, interleaved, on the ten raw KITTI scans; one Markdown row per round and binary with
# the whole call's median, the point-label step's median and the ratio to Patchwork++'s median.
#   bash perf/point_labels_pair.sh PWPP_DRIVER BEFORE_VKTERRAIN AFTER_VKTERRAIN [REPEAT] [ROUNDS]
# LAVAPIPE=1 adds both binaries on --backend vulkan (VK_ICD_FILENAMES: lavapipe by default).
set -euo pipefail
cd "$(dirname "$0")/.."
pwpp=$1 before=$2 after=$3 repeat=${4:-3} rounds=${5:-3}
shared=$(cd .. && pwd)/shared
if [ ! -d "$shared/data/real/kitti_raw_10" ] || [ ! -x "$pwpp" ]; then
  echo "point_labels_pair: skipped: $shared/data/real/kitti_raw_10 or $pwpp is absent"
  exit 0
fi
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
export VKTERRAIN_PROGRESS=0
raw=("$shared"/data/real/kitti_raw_10/*.bin)
medians='import json, sys; d = json.load(sys.stdin); print(d["per_scan_ms"]["median"], d["point_labels_ms"]["median"])'
echo "| round | load | Patchwork++ median ms | binary | backend | median ms | ratio to Patchwork++ | point-label step median ms |"
echo "|---|---|---|---|---|---|---|---|"
for r in $(seq 1 "$rounds"); do
  load=$(cut -d' ' -f1 /proc/loadavg)
  pw=$("$pwpp" --reps "$repeat" "${raw[@]}" | /usr/bin/python3 -c "
import sys, statistics
print(statistics.median(float(v) for l in sys.stdin for v in l.split()[7:]))")
  runs=("before cpu $before" "after cpu $after")
  [ "${LAVAPIPE:-0}" = 1 ] && runs+=("before vulkan $before" "after vulkan $after")
  for run in "${runs[@]}"; do
    read -r name backend bin <<<"$run"
    read -r total step < <("$bin" bench scans "${raw[@]}" --repeat "$repeat" --backend "$backend" \
      --point-labels --json | /usr/bin/python3 -c "$medians")
    /usr/bin/python3 -c "
print('| $r | $load | %.1f | $name | $backend | %.1f | %.2f | %.2f |' % ($pw, $total, $total / $pw, $step))"
  done
done
