#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Per-point labels against Patchwork++ (issue 26 item 5): quality by leave one sequence out on
# the labelled SemanticKITTI scans (perf/real_points.py) and speed on the ten raw KITTI scans
# (Patchwork++'s driver and `vkterrain bench scans --point-labels`, interleaved in one run).
# Patchwork++ is built from ../shared/peers into the work directory; skips where it is absent.
#   bash perf/point_labels.sh [BUILD_DIR] [REPEAT] [ROUNDS]   -> Markdown on stdout
# PWPP_DRIVER=path reuses a built driver; KEEP=DIR keeps (and reuses) the work directory;
# QUALITY=0 times only; POSTERIOR=1 adds posterior.npy's reliability tables (perf/point_posterior.py,
# the final temperature and T = 3).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
repeat=${2:-5}
rounds=${3:-2}
shared=$(cd .. && pwd)/shared
if [ ! -d "$shared/data/real/kitti_raw_10" ] || [ ! -f "$shared/peers/build-patchworkpp.sh" ]; then
  echo "point_labels: skipped: $shared (real scans, Patchwork++) is absent"
  exit 0
fi
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
export VKTERRAIN_PROGRESS=0
work=${KEEP:-$(mktemp -d)}
mkdir -p "$work"
pwpp=${PWPP_DRIVER:-$(bash "$shared/peers/build-patchworkpp.sh" "$work/pwpp" | tail -1)}
echo "## Per-point labels against Patchwork++"
echo
echo "tree $(git rev-parse --short HEAD), $(date -u +%F), load $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
echo
if [ "${QUALITY:-1}" != 0 ]; then
  echo "### Ground points, leave one sequence out, default thresholds (CPU reference; rule v2 truth for training)"
  echo
  /usr/bin/python3 perf/real_points.py --build "$build" --pwpp "$pwpp" --keep "$work/real" \
    --json-out "$work/default.json"
  echo
  echo "### The same, thresholds chosen per fold on the other 7 sequences (perf/point_thresholds.py)"
  echo
  /usr/bin/python3 perf/point_thresholds.py --build "$build" --work "$work/real" \
    --pwpp-json "$work/default.json" >"$work/folds.json"
  /usr/bin/python3 perf/real_points.py --build "$build" --pwpp "$pwpp" --keep "$work/real" \
    --tag nested --fold-classify "$work/folds.json"
  echo
fi
if [ "${POSTERIOR:-0}" = 1 ]; then
  for t in 0 3; do
    echo "### posterior.npy, leave one sequence out, --posterior-temperature $t (0: the final one)"
    echo
    /usr/bin/python3 perf/point_posterior.py --build "$build" --keep "$work/real" \
      --posterior-temperature "$t" --tag "posterior-t$t"
    echo
  done
fi
echo "### Speed on kitti_raw_10 (10 scans x $repeat calls per round; ms per scan)"
echo
echo "| round | Patchwork++ median | CPU path + point labels median | ratio | lavapipe + point labels median | ratio |"
echo "|---|---|---|---|---|---|"
raw=("$shared"/data/real/kitti_raw_10/*.bin)
for r in $(seq 1 "$rounds"); do
  pw=$("$pwpp" --reps "$repeat" "${raw[@]}" | /usr/bin/python3 -c "
import sys, statistics
print(statistics.median(float(v) for l in sys.stdin for v in l.split()[7:]))")
  cpu=$("$build/bin/vkterrain" bench scans "${raw[@]}" --repeat "$repeat" --backend cpu \
    --point-labels --json | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['per_scan_ms']['median'])")
  lvp=$("$build/bin/vkterrain" bench scans "${raw[@]}" --repeat "$repeat" --backend vulkan \
    --point-labels --json | /usr/bin/python3 -c "import json,sys; print(json.load(sys.stdin)['per_scan_ms']['median'])")
  /usr/bin/python3 -c "
pw, cpu, lvp = $pw, $cpu, $lvp
print('| %d | %.1f | %.1f | %.2f | %.1f | %.2f |' % ($r, pw, cpu, cpu / pw, lvp, lvp / pw))"
done
