#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Regenerates the measured figures. Each benchmark below runs on the default Vulkan device
# (lavapipe unless VK_ICD_FILENAMES says otherwise); its raw output and one Markdown table,
# headed by the command, device, date, tree and load, go to perf/results/NAME.{json,md}; then
# perf/RESULTS.md is rewritten from every perf/results/*.md (other topics' tables included).
#
#   bash perf/run.sh                       # every benchmark (tens of minutes on 2 cores)
#   bash perf/run.sh bench_grid table1     # the named ones
#   bash perf/run.sh --index               # perf/RESULTS.md only
#   VKT_BENCH_REPS=3 bash perf/run.sh ...  # fewer repetitions (default 9)
#
# Run it on a quiet machine: the load goes into every table, and figures measured under load are
# not comparable with quiet ones. Builds first (tools/setup.sh) unless VKT_BIN_DIR is given.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=$root/perf/results
tables=$root/perf/tables.py
reps=${VKT_BENCH_REPS:-9}
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
export VKTERRAIN_PROGRESS=0

# The product's order: runtime, pipeline A, spectral, texture, classifiers, B, C.
# Names without a command here (quality, fusion_accuracy, striper_accuracy, other topics'
# tables) are kept as they are and listed in that order, the rest alphabetically after them.
ORDER=(bench_runtime bench_grid bench_mrf table1 quality bench_spectral bench_texture
  bench_classify bench_fusion fusion_accuracy bench_striper striper_accuracy build_flags)
declare -A TITLE=(
  [bench_runtime]="Runtime: dispatch overhead"
  [bench_grid]="Pipeline A: binning and cell features"
  [bench_mrf]="Pipeline A: Gibbs sweeps and scan to labels"
  [table1]="Pipeline A: 000 Table I"
  [quality]="Pipeline A: obstacle and drivable recall"
  [bench_spectral]="Spectral: detrend, real FFT, PSD"
  [bench_texture]="Texture: GLCM and Haralick features"
  [bench_classify]="Classifiers: PNN and SVM"
  [bench_fusion]="Pipeline B: per-patch latency"
  [bench_striper]="Pipeline C: laser line striper"
)
# Google Benchmark binaries: repetitions interleaved; the JSON keeps every repetition (min and
# max), the console shows the aggregates.
GBENCH_ARGS="--benchmark_repetitions=$reps --benchmark_enable_random_interleaving=true \
--benchmark_display_aggregates_only=true"
# Experiments: vkterrain commands that write a Markdown table to @MD@ (and their files to @OUT@).
declare -A EXPERIMENT=(
  [table1]="bench table1 --frames 50 --backend vulkan --svg @OUT@/table1.svg --markdown @MD@"
)

bin=${VKT_BIN_DIR:-}
if [ -z "$bin" ] && [ "${1:-}" != --index ]; then
  bash "$root/tools/setup.sh" >&2
  bin=$root/build/bin
fi

load() { cut -d' ' -f1-3 /proc/loadavg; }
device() {
  "$bin/vkterrain" devices --json 2>/dev/null | python3 -c '
import json, sys
chosen = [d for d in json.load(sys.stdin).get("devices", []) if d.get("chosen")]
print("%s (%s)" % (chosen[0]["name"], chosen[0]["driver"]) if chosen else "no Vulkan device")' ||
    echo "unknown device"
}

# meta FILE COMMAND LOAD_BEFORE START: the header's facts, as JSON for tables.py.
meta() {
  local tree dirty
  tree=$(git -C "$root" rev-parse --short HEAD)
  dirty=$(git -C "$root" status --porcelain -- host runtime shaders perf tools | head -n 1)
  python3 - "$1" "$2" "$tree${dirty:+ (uncommitted changes)}" "$3 -> $(load)" "$4" \
    "$(device)" <<'EOF'
import json, sys, time
path, command, tree, load, start, device = sys.argv[1:7]
end = time.strftime("%Y-%m-%d %H:%M", time.gmtime())
json.dump({"command": command, "tree": tree, "load": load + " (1, 5, 15 min)",
           "date": f"{start}-{end[11:]} UTC", "device": device + ", " +
           f"{__import__('os').cpu_count()} CPU cores"}, open(path, "w"))
EOF
}

run_one() {
  local name=$1 start before cmd tmp
  start=$(date -u +%Y-%m-%d\ %H:%M)
  before=$(load)
  tmp=$(mktemp -d)
  if [ -n "${EXPERIMENT[$name]:-}" ]; then
    cmd="vkterrain ${EXPERIMENT[$name]}"
    cmd=${cmd//@OUT@/perf/results}
    local run=${cmd//@MD@/$tmp/body.md}
    (cd "$root" && "$bin/$run") >"$tmp/stdout"
    meta "$tmp/meta.json" "${cmd//@MD@/perf/results/$name.md}" "$before" "$start"
    python3 "$tables" wrap "${TITLE[$name]}" "$tmp/meta.json" "$tmp/body.md" >"$out/$name.md"
  elif [ -x "$bin/$name" ]; then
    cmd="$name $GBENCH_ARGS"
    "$bin/$name" $GBENCH_ARGS --benchmark_out="$out/$name.json" --benchmark_out_format=json >&2
    meta "$tmp/meta.json" "VK_ICD_FILENAMES=$VK_ICD_FILENAMES build/bin/$cmd" "$before" "$start"
    python3 "$tables" bench "$out/$name.json" "${TITLE[$name]:-$name}" "$tmp/meta.json" \
      >"$out/$name.md"
  else
    echo "perf/run.sh: $name: no such benchmark in $bin or experiment (${ORDER[*]})" >&2
    rm -rf "$tmp"
    return 1
  fi
  rm -rf "$tmp"
  echo "perf/run.sh: perf/results/$name.md" >&2
}

mkdir -p "$out"
if [ "${1:-}" != --index ]; then
  names=("$@")
  if [ "${#names[@]}" -eq 0 ]; then
    for n in "${ORDER[@]}"; do
      if [ -n "${EXPERIMENT[$n]:-}" ] || [ -x "$bin/$n" ]; then names+=("$n"); fi
    done
  fi
  for n in "${names[@]}"; do run_one "$n"; done
fi
python3 "$tables" index "$out" "${ORDER[@]}" >"$root/perf/RESULTS.md"
echo "perf/run.sh: perf/RESULTS.md" >&2
