#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Soak of pipeline A (issue 30 item 2): FRAMES frames (default 10,000) through one classifier,
# the raw HDL-64E scans of ../shared/data/real/kitti_raw_10 in turn, four runs: the many-scan
# CLI (`vkterrain classify DIR`: read, classify, write each frame; FRAMES links to the scans) and
# the Python classifier (classify() alone), each on lavapipe (--backend vulkan) and on the CPU.
# Each run records its resident memory every 100 frames and the per-frame p50, p99 and max;
# perf/results/soak.md gets one table (command, device, date, tree, load).
#   bash perf/soak.sh [FRAMES]          # about 10 to 20 minutes a run at 10,000 on 2 loaded cores
#   VKT_SOAK_RUNS="cli-cpu py-cpu" bash perf/soak.sh 1000   # some runs only
#   VKT_SOAK_FIFO=10 bash perf/soak.sh   # each run at SCHED_FIFO priority 10 (chrt, root): on a
#                                        # shared machine, the classifier's own tail, not the
#                                        # other tenants' time slices (as an onboard process runs)
# Targets: resident growth after the first 100 frames <= 2 MB; p99 <= 1.5 x p50.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
frames=${1:-10000}
bin=${VKT_BIN_DIR:-$root/build/bin}
scans=${VKT_SOAK_SCANS:-$root/../shared/data/real/kitti_raw_10}
runs=${VKT_SOAK_RUNS:-cli-vulkan cli-cpu py-vulkan py-cpu}
out=${VKT_SOAK_OUT:-$root/perf/results/soak.md}
fifo=${VKT_SOAK_FIFO:-}
run_as=()
if [ -n "$fifo" ]; then
  [[ $fifo =~ ^[0-9]+$ ]] && [ "$fifo" -ge 1 ] && [ "$fifo" -le 99 ] ||
    { echo "soak: VKT_SOAK_FIFO must be a priority in 1..99, got '$fifo'" >&2; exit 2; }
  chrt -f "$fifo" true 2>/dev/null ||
    { echo "soak: cannot run at SCHED_FIFO $fifo here (chrt needs root or CAP_SYS_NICE)" >&2; exit 1; }
  run_as=(chrt -f "$fifo")
fi
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
export VKTERRAIN_PROGRESS=0
[ -x "$bin/vkterrain" ] || { echo "soak: no $bin/vkterrain (bash tools/setup.sh vkterrain)" >&2; exit 1; }
ls "$scans"/*.bin >/dev/null 2>&1 || { echo "soak: no scans in $scans" >&2; exit 1; }
work=$(mktemp -d /tmp/vkt-soak.XXXXXX)
trap 'rm -rf "$work"' EXIT

# FRAMES links frame_00000.bin ... cycling the scans (distinct stems: distinct output folders).
mkdir "$work/frames"
mapfile -t files < <(ls "$scans"/*.bin)
python3 - "$work/frames" "$frames" "${files[@]}" <<'PY'  # one process: 10,000 ln forks take minutes
import os, sys
d, n, files = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
for k in range(n):
    os.symlink(files[k % len(files)], os.path.join(d, f"frame_{k:05d}.bin"))
PY

load() { cut -d' ' -f1 /proc/loadavg; }
results=()
for run in $runs; do
  backend=${run#*-}
  before=$(load)
  case $run in
    cli-*)
      "${run_as[@]}" "$bin/vkterrain" classify "$work/frames" --backend "$backend" --out "$work/out" --json \
        > "$work/$run.raw"
      rm -rf "$work/out"
      python3 - "$work/$run.raw" "$run" > "$work/$run.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
json.dump({"run": "cli", "backend": r["backend"], "device": r["device"], "frames": r["classified"],
           "per_frame_ms": r["per_scan_ms"], "resident_kb": r["resident_kb"]}, sys.stdout)
PY
      ;;
    py-*)
      PYTHONPATH=$(dirname "$bin")/python "${run_as[@]}" /usr/bin/python3 "$root/perf/soak.py" python "$backend" \
        "$frames" "${files[@]}" > "$work/$run.json" ;;
    *) echo "soak: unknown run $run (cli-vulkan, cli-cpu, py-vulkan, py-cpu)" >&2; exit 2 ;;
  esac
  python3 - "$work/$run.json" "$before -> $(load)" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); r["load"] = sys.argv[2]; json.dump(r, open(sys.argv[1], "w"))
PY
  echo "soak: $run done ($(date -u +%H:%M:%S))" >&2
  results+=("$work/$run.json")
done

[ -s "$out" ] || printf '# Soak: ten thousand frames through one classifier (issue 30 item 2)\n' > "$out"
{
  echo
  echo "## Soak, $frames frames ($(date -u '+%Y-%m-%d %H:%M UTC'), tree $(git -C "$root" rev-parse --short HEAD))"
  echo
  echo "- command: \`${fifo:+VKT_SOAK_FIFO=$fifo }bash perf/soak.sh $frames\` (runs: $runs${fifo:+, each at SCHED_FIFO priority $fifo}); cli = \`vkterrain classify DIR --backend B --json\`"
  echo "  over $frames links cycling $(basename "$scans") (read, classify, write per frame); python = TerrainClassifier.classify() alone"
  echo "- device: lavapipe for vulkan (the CLI's device column), the CPU reference for cpu; $(nproc) cores shared"
  echo "- resident: VmRSS every 100 frames; growth = the largest sample after the first minus the first"
  echo
} >> "$out"
python3 "$root/perf/soak.py" report "$out" "${results[@]}"
echo "soak: table appended to $out" >&2
