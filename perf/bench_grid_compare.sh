#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Before/after of the grid pass, side by side: bench_grid of two builds (BASE_BIN, NEW_BIN), the
# Vulkan benchmarks (both moment paths interleaved in each process, 5 repetitions) by default
# and under VKTERRAIN_PATHS=gpu, run in turn for two rounds, then the pass build times; prints
# the medians of each benchmark over both rounds (perf/results/gpu-ready.md, int32-pair section).
#   bash perf/bench_grid_compare.sh BASE_BIN NEW_BIN OUT_DIR
set -euo pipefail
base=$1 new=$2 out=$3
mkdir -p "$out"
export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
export VKTERRAIN_PIPELINE_CACHE=off
filter='BM_CellFeaturesVulkan/|BM_CellFeaturesVulkanPasses'
common=(--benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
        --benchmark_min_time=0.5 --benchmark_format=json)
for round in 1 2; do
  uptime >>"$out/load.txt"
  nice -n 5 "$base" --benchmark_filter="$filter" "${common[@]}" >"$out/base_cpu_$round.json"
  nice -n 5 "$new" --benchmark_filter="$filter" "${common[@]}" >"$out/new_cpu_$round.json"
  # the old straight-line form takes seconds to build per repetition: the totals only
  VKTERRAIN_PATHS=gpu nice -n 5 "$base" --benchmark_filter='BM_CellFeaturesVulkan/' "${common[@]}" \
    >"$out/base_gpu_$round.json"
  VKTERRAIN_PATHS=gpu nice -n 5 "$new" --benchmark_filter="$filter" "${common[@]}" \
    >"$out/new_gpu_$round.json"
done
build=(--benchmark_filter=BM_CellFeaturePassBuild --benchmark_repetitions=3 --benchmark_format=json)
nice -n 5 "$base" "${build[@]}" >"$out/base_build.json"
nice -n 5 "$new" "${build[@]}" >"$out/new_build.json"
VKTERRAIN_PATHS=gpu nice -n 5 "$new" "${build[@]}" >"$out/new_gpu_build.json"
uptime >>"$out/load.txt"
python3 - "$out" <<'PY'
import collections, glob, json, os, re, statistics, sys
out = sys.argv[1]
vals = collections.defaultdict(lambda: collections.defaultdict(list))
for f in sorted(glob.glob(os.path.join(out, "*_[12].json"))):
    tag = re.sub(r"_[12]\.json$", "", os.path.basename(f))
    for b in json.load(open(f))["benchmarks"]:
        if b.get("run_type") != "iteration":
            continue
        name = b["name"].split("/min_time")[0]
        vals[(tag, name)]["real_ms"].append(b["real_time"])
        for k, v in b.items():
            if k == "process_cpu_ms" or k.startswith(("bin_", "cell_")):
                vals[(tag, name)][k].append(v)
for (tag, name), kv in sorted(vals.items()):
    print(tag, name, " ".join(f"{k}={statistics.median(v):.3g}" for k, v in kv.items()),
          f"(n={len(kv['real_ms'])})")
for f in sorted(glob.glob(os.path.join(out, "*build.json"))):
    for b in json.load(open(f))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            print(os.path.basename(f), b["name"], f"{b['real_time']:.4g} ms wall,",
                  f"{b.get('process_cpu_ms', 0):.4g} ms CPU")
PY
