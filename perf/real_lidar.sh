#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Pipeline A on real HDL-64E scans side by side with Patchwork++ (issue 16): quality on the two
# labelled SemanticKITTI dev scans (train on one, score on the other, and the reverse) and speed
# on the ten raw KITTI scans, both measured in this one run. Patchwork++ is built from
# ../shared/peers into the work directory (never linked into the product); the script skips,
# with one line, when ../shared is absent.
#   bash perf/real_lidar.sh [BUILD_DIR] [REPEAT] [ROUNDS]   -> Markdown on stdout
# PWPP_DRIVER=path reuses a driver built before (the build takes minutes on a loaded machine).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
repeat=${2:-5}
rounds=${3:-3}
source perf/real_common.sh
real_setup real_lidar semantickitti_dev "$build"
dev=$data/semantickitti_dev
scans=(000001 000002)
j() { python3 -c "import json,sys; d=json.load(sys.stdin); print(' '.join(str(eval(e, {}, d)) for e in sys.argv[1:]))" "$@"; }

echo "## Real scans: quality and speed against Patchwork++"
echo
echo "tree $(git rev-parse --short HEAD), $(date -u +%F), load $(cut -d' ' -f1-3 /proc/loadavg), device of the Vulkan rows: lavapipe"
echo
for s in "${scans[@]}"; do
  mkdir -p "$work/$s"
  ln -s "$dev/velodyne/$s.npy" "$work/$s/scan.npy"
  $vkt truth --points "$dev/velodyne/$s.npy" --point-labels "$dev/labels/$s.npy" \
    --out "$work/$s/truth.npy" --json >/dev/null
done
mkdir -p "$work/pw"
"$pwpp" --reps 1 --out "$work/pw" "$dev/velodyne/000001.npy" "$dev/velodyne/000002.npy" >/dev/null

score() {  # model scan -> one Markdown row
  local model=$1 s=$2 name=$3
  $vkt classify "$dev/velodyne/$s.npy" --model "$model" --backend cpu --out "$work/o" --json >/dev/null
  $vkt eval --labels "$work/o/labels.npy" --points "$dev/velodyne/$s.npy" \
    --point-labels "$dev/labels/$s.npy" --json |
    j "'| $name | $s | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f |' % (obstacle_recall, drivable_recall, recall['road'], precision['obstacle'], ground_precision, ground_recall, ground_f1)"
}
echo "### Quality (0.5 m cells, 100 m grid, CPU reference; truth by host/eval/label_truth.h)"
echo
echo "| model | scored on | obstacle recall | drivable recall | road recall | obstacle precision | ground precision | ground recall | ground F1 |"
echo "|---|---|---|---|---|---|---|---|---|"
$vkt train --scans "$work/000002" --backend cpu --out "$work/m2.json" --json >/dev/null
$vkt train --scans "$work/000001" --backend cpu --out "$work/m1.json" --json >/dev/null
score "$work/m2.json" 000001 "train defaults on 000002 (unseen)"
score "$work/m1.json" 000002 "train defaults on 000001 (unseen)"
score real 000001 "built-in real (trained on both: seen)"
score real 000002 "built-in real (trained on both: seen)"
score sim 000001 "built-in sim"
score sim 000002 "built-in sim"
for s in "${scans[@]}"; do
  $vkt eval --ground-mask "$work/pw/${s}_first.npy" --points "$dev/velodyne/$s.npy" \
    --point-labels "$dev/labels/$s.npy" --json |
    j "'| Patchwork++ (its ground mask, points in the grid) | $s | - | - | - | - | %.3f | %.3f | %.3f |' % (ground_precision, ground_recall, ground_f1)"
done
for s in "${scans[@]}"; do
  /usr/bin/python3 perf/ground_ceiling.py "$dev/velodyne/$s.npy" "$dev/labels/$s.npy" "$work/$s/truth.npy" "$s"
done
echo
echo "### Speed on kitti_raw_10 (10 scans x $repeat calls, $rounds rounds interleaved; ms per scan)"
echo
echo "| round | Patchwork++ median | max | CPU path median | max | ratio median | ratio max | lavapipe median | max | ratio median | ratio max |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
raw=("$data"/kitti_raw_10/*.bin)
for r in $(seq 1 "$rounds"); do
  pw=$("$pwpp" --reps "$repeat" "${raw[@]}" | python3 -c "
import sys, statistics
t = [float(v) for l in sys.stdin for v in l.split()[7:]]
print(statistics.median(t), max(t))")
  cpu=$($vkt bench scans "${raw[@]}" --repeat "$repeat" --backend cpu --json | j "per_scan_ms['median']" "per_scan_ms['max']")
  vk=$($vkt bench scans "${raw[@]}" --repeat "$repeat" --backend vulkan --json | j "per_scan_ms['median']" "per_scan_ms['max']")
  python3 -c "
pm, px = map(float, '$pw'.split()); cm, cx = map(float, '$cpu'.split()); vm, vx = map(float, '$vk'.split())
print(f'| $r | {pm:.1f} | {px:.1f} | {cm:.1f} | {cx:.1f} | {cm/pm:.2f} | {cx/px:.2f} | {vm:.1f} | {vx:.1f} | {vm/pm:.2f} | {vx/px:.2f} |')"
done
echo
echo "load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
