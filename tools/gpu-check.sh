#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Everything we want to know from one machine with a Vulkan GPU, in one command:
#   bash tools/gpu-check.sh OUT_DIR [--quick]
# Builds with every core (tools/setup.sh), then on the default device (VKTERRAIN_DEVICE picks
# another): `vkterrain devices --json`; every test binary with the validation layer on (when it
# is installed) on the device's own paths; `bench table1` at 100 m and 200 m (Vulkan and
# Multicore); scan to labels over ../shared/data/real/kitti_raw_10 (`bench scans` where the CLI
# has it, else one `classify` per scan); the per-pass `--profile --json` of one classify; the
# key bench_* cases of the grid, MRF, spectral, texture and classify passes. Each step's output
# lands in OUT_DIR; OUT_DIR/summary.json and summary.md hold the device, the driver, each
# figure and every failure. A failed step is recorded and the others still run; the exit status
# is 1 when any step failed.
#
# --quick: no build (VKT_BIN_DIR or build/bin), one test binary, small sizes: the same steps in
# 20-40 s on lavapipe (2 loaded cores), so that ctest can run it (test gpu_check_quick) and it
# cannot rot.
# On a 16-core one-GPU machine the full run takes well under 8 minutes, build included.
set -uo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# VKT_BUILD_DIR: relative to the checkout, or absolute.
build="$(cd "$root" && realpath -m -- "${VKT_BUILD_DIR:-build}")"
if [ $# -lt 1 ] || [ "${1:0:1}" = "-" ]; then
  echo "usage: bash tools/gpu-check.sh OUT_DIR [--quick]" >&2
  exit 2
fi
out="$1"
quick=0
if [ "${2:-}" = "--quick" ]; then
  quick=1
elif [ $# -gt 1 ]; then
  echo "gpu-check: unknown option '$2' (only --quick)" >&2
  exit 2
fi
mkdir -p "$out" || exit 1
out="$(cd "$out" && pwd)"
: >"$out/steps.tsv"
cores=$(nproc)

# run_step NAME COMMAND...: runs it with stdout to NAME.out and stderr to NAME.err, and
# records name, status and seconds in steps.tsv.
run_step() {
  local name="$1"
  shift
  local t0 rc seconds
  t0=$EPOCHREALTIME
  "$@" >"$out/$name.out" 2>"$out/$name.err"
  rc=$?
  seconds=$(awk -v a="$t0" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }')
  printf '%s\t%s\t%s\n' "$name" "$rc" "$seconds" >>"$out/steps.tsv"
  printf 'gpu-check: %-16s %s (%s s)\n' "$name" "$([ $rc -eq 0 ] && echo ok || echo "FAILED, exit $rc")" \
    "$seconds" >&2
  return 0
}

if [ $quick -eq 0 ]; then
  # setup.sh builds with -j $(nproc): every core.
  run_step build bash "$root/tools/setup.sh"
  bin="$build/bin"
else
  bin="${VKT_BIN_DIR:-$build/bin}"
fi
vkt="$bin/vkterrain"
# Timings run without the validation layer; only the tests turn it on.
unset VKTERRAIN_VALIDATION VKTERRAIN_PATHS VKTERRAIN_FORCE_STAGING VKTERRAIN_NO_INT64
export VKTERRAIN_PROGRESS=0

run_step devices "$vkt" devices --json

# Tests: every test binary (one process each, all cores), validation on when the layer loads.
validation=0
if VKTERRAIN_VALIDATION=1 "$vkt" selfcheck --backend vulkan --elements 1000 >/dev/null 2>&1; then
  validation=1
fi
run_tests() {
  local list=("$bin"/test_*)
  [ $quick -eq 1 ] && list=("$bin/test_selfcheck")
  mkdir -p "$out/tests"
  printf '%s\n' "${list[@]}" | VKTERRAIN_VALIDATION=$validation VKT_BIN_DIR="$bin" \
    VKT_SOURCE_DIR="$root" VKTERRAIN_PIPELINE_CACHE="$out/pipeline-cache" \
    xargs -P "$cores" -I{} sh -c \
    'n=$(basename {}); {} --gtest_output=json:'"$out"'/tests/$n.json >'"$out"'/tests/$n.log 2>&1 \
       || echo "$n" >>'"$out"'/tests/failed.txt'
  [ ! -s "$out/tests/failed.txt" ]
}
rm -f "$out/tests/failed.txt"
run_step tests run_tests

# Table I (000) at 100 m and 200 m: Vulkan and Multicore side by side.
frames=20
[ $quick -eq 1 ] && frames=2
run_step table1 "$vkt" bench table1 --grids 100 200 --frames $frames \
  --algorithms multicore vulkan --svg "" --markdown "$out/table1.md" --json

# Real scans to labels: bench scans where the CLI has it, else one classify per scan.
# The shared data: ../shared beside the checkout, or VKT_SHARED_DIR (a worktree elsewhere).
scans="${VKT_SHARED_DIR:-$root/../shared}/data/real/kitti_raw_10"
scan_list=()
if [ -d "$scans" ]; then
  for f in "$scans"/*.bin; do scan_list+=("$f"); done
  [ $quick -eq 1 ] && scan_list=("${scan_list[0]}")
fi
classify_scans() {
  local i=0
  for f in "${scan_list[@]}"; do
    "$vkt" classify "$f" --backend vulkan --json --out "$out/scans/$i" >"$out/scans/$i.json" || return 1
    i=$((i + 1))
  done
}
if [ ${#scan_list[@]} -gt 0 ]; then
  mkdir -p "$out/scans"
  if "$vkt" bench scans --help >/dev/null 2>&1; then
    run_step scans "$vkt" bench scans "${scan_list[@]}" --backend vulkan --json
  else
    run_step scans classify_scans
  fi
  profile_scan="${scan_list[0]}"
else
  echo "gpu-check: $scans is absent: no real scans timed" >&2
  run_step simulate "$vkt" simulate scan --scene rural --seed 1 --out "$out/sim"
  profile_scan="$out/sim/scan.bin"
fi

# The per-pass profile of one classify (first a warm-up run: pipeline cache, first touch).
"$vkt" classify "$profile_scan" --backend vulkan --out "$out/profile" >/dev/null 2>&1
run_step profile "$vkt" classify "$profile_scan" --backend vulkan --profile --json \
  --out "$out/profile"

# Key benchmark cases (JSON). --quick: the smallest of them, one repetition.
bench() {  # bench NAME FILTER
  if [ ! -x "$bin/bench_$1" ]; then  # benchmarks are optional in the build (Google Benchmark)
    run_step "bench_$1" sh -c "echo 'bench_$1 was not built (libbenchmark-dev missing?)' >&2; exit 127"
    return
  fi
  local args=(--benchmark_filter="$2" --benchmark_format=json)
  [ $quick -eq 1 ] && args+=(--benchmark_min_time=0.01)
  run_step "bench_$1" "$bin/bench_$1" "${args[@]}"
}
if [ $quick -eq 1 ]; then
  bench spectral 'BM_VulkanRealFft/0/'
  bench texture 'BM_GlcmImage_Vulkan/32'
else
  bench grid 'BM_CellFeaturesVulkan'
  bench mrf 'BM_Sweeps/naive:0|BM_SweepKernels/kernel:[012]/|BM_ScanToLabels'
  bench spectral 'BM_VulkanRealFft|BM_VulkanPsdPipeline|BM_FftwRealFft'
  bench texture 'BM_GlcmImage|BM_GlcmPatches_Vulkan'
  bench classify 'BM_PnnVulkan|BM_SvmVulkan'
fi

python3 "$root/tools/gpu_check_summary.py" "$out" --quick=$quick --validation=$validation
