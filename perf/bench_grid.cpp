// SPDX-License-Identifier: Apache-2.0
// Binning + cell features of one simulated HDL-64E scan (rural, seed 1, ~112k returns) into
// a 100 m grid of 0.5 m cells (200 x 200), on the Vulkan device and with the CPU reference,
// in one run. Both are checked to agree bit for bit (exact integer moments, cell_features.h)
// before anything is timed.
//   BM_CellFeaturesVulkan  upload + the 6 recorded binning/feature dispatches + wait (the
//                          onboard path: CellFeaturePass made once, reused every scan)
//   BM_CellFeaturesCpu     compute_cell_features_cpu
//   BM_CellFeaturesVulkanPasses  the same Vulkan run with GPU timestamps per pass; counters are
//                          the median per-pass milliseconds over the iterations
//   BM_CellFeaturePassBuild  making a CellFeaturePass (its six pipelines, no pipeline cache)
// Arg int32_pairs: 0 the device's moment path (Int64 on lavapipe), 1 the int32-pair path (issue
// 20's target: at most 1.2x the Int64 pass on lavapipe).
// Counter process_cpu_ms: CPU time of the whole process per iteration, every thread (for
// lavapipe: its worker threads), the work done regardless of how the scheduler shares cores.
// Run (one line):
//   VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json build-grid/bin/bench_grid
//   --benchmark_repetitions=9 --benchmark_enable_random_interleaving=true
//   --benchmark_report_aggregates_only=true
// Target (issue 3): Vulkan <= 5 ms on lavapipe (2 cores) and not slower than the CPU.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>
#include <stdexcept>

#include "host/grid/cell_features.h"
#include "host/sim/scan_sim.h"
#include "runtime/vkt.h"

namespace {

const vkt::sim::SimulatedScan& scan() {
  static vkt::sim::SimulatedScan s = [] {
    vkt::sim::ScanSimOptions o;
    o.scene = "rural";
    o.seed = 1;
    return vkt::sim::simulate_scan(o);
  }();
  return s;
}

const vkt::grid::GridSpec kGrid{100.0f, 0.5f};

// CPU time of the whole process (every thread: lavapipe's workers too), in ms. On a loaded
// machine wall time mostly measures the scheduler; this measures the work done.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (double(u.ru_utime.tv_sec) + double(u.ru_stime.tv_sec)) * 1e3 +
         (double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_usec)) * 1e-3;
}

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

void check_equal(const vkt::grid::CellFeatures& got, const vkt::grid::CellFeatures& ref) {
  if (got.values.size() != ref.values.size() || got.dropped_points != ref.dropped_points)
    throw std::runtime_error(
        "bench_grid: Vulkan and CPU disagree on the grid shape or dropped points");
  for (size_t i = 0; i < ref.values.size(); ++i) {
    if (got.values[i] != ref.values[i])
      throw std::runtime_error("bench_grid: Vulkan and CPU disagree at element " +
                               std::to_string(i));
  }
}

// Arg 0: the device's moment path (Int64 on lavapipe), 1: the int32-pair path.
void BM_CellFeaturesVulkan(benchmark::State& state) {
  auto& ctx = context();
  const auto& pts = scan().points;
  const auto path =
      state.range(0) ? vkt::grid::MomentPath::Int32Pairs : vkt::grid::MomentPath::Auto;
  vkt::grid::CellFeaturePass pass(ctx, kGrid, pts.size(), path);
  pass.run(pts);
  check_equal(pass.download(), vkt::grid::compute_cell_features_cpu(pts, kGrid));
  double t0 = process_cpu_ms();
  for (auto _ : state) pass.run(pts);
  state.counters["process_cpu_ms"] = (process_cpu_ms() - t0) / double(state.iterations());
  state.counters["points"] = double(pts.size());
  state.SetLabel(ctx.info().name +
                 (pass.moment_path() == vkt::grid::MomentPath::Int64 ? " int64" : " int32 pairs"));
}
BENCHMARK(BM_CellFeaturesVulkan)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("int32_pairs")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

void BM_CellFeaturesVulkanPasses(benchmark::State& state) {
  auto& ctx = context();
  const auto& pts = scan().points;
  const auto path =
      state.range(0) ? vkt::grid::MomentPath::Int32Pairs : vkt::grid::MomentPath::Auto;
  vkt::grid::CellFeaturePass pass(ctx, kGrid, pts.size(), path);
  pass.run(pts);
  std::map<std::string, std::vector<double>> ms;
  vkt::Profiler profiler;
  for (auto _ : state) {
    profiler.clear();
    pass.run(pts, &profiler);
    for (const auto& p : profiler.passes()) ms[p.name].push_back(p.total_ms);
  }
  for (auto& [name, v] : ms) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    state.counters[name] = v[v.size() / 2];
  }
  // Occupied cells: those the int32-pair path's soft-double passes run over (its indirect
  // dispatches); the int64 pass runs every cell.
  const auto f = pass.download();
  size_t occupied = 0;
  for (size_t c = 0; c < f.values.size(); c += size_t(f.features)) occupied += f.values[c] > 0;
  state.counters["occupied_cells"] = double(occupied);
  state.SetLabel(ctx.info().name +
                 (pass.moment_path() == vkt::grid::MomentPath::Int64 ? " int64" : " int32 pairs"));
}
BENCHMARK(BM_CellFeaturesVulkanPasses)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("int32_pairs")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// Making a CellFeaturePass: its six pipelines built by the driver (a context without the on-disk
// pipeline cache, which lavapipe 22.3 does not use anyway). Arg as BM_CellFeaturesVulkan: the
// int32-pair pass builds soft-double shaders (shaders/soft_f64.glsl).
void BM_CellFeaturePassBuild(benchmark::State& state) {
  static auto ctx = [] {
    vkt::ContextOptions o;
    o.pipeline_cache = false;
    return std::make_unique<vkt::Context>(o);
  }();
  const auto path =
      state.range(0) ? vkt::grid::MomentPath::Int32Pairs : vkt::grid::MomentPath::Auto;
  double t0 = process_cpu_ms();
  for (auto _ : state) {
    vkt::grid::CellFeaturePass pass(*ctx, kGrid, 1000, path);
    benchmark::DoNotOptimize(pass.moment_path());
  }
  state.counters["process_cpu_ms"] = (process_cpu_ms() - t0) / double(state.iterations());
  state.SetLabel(ctx->info().name +
                 (path == vkt::grid::MomentPath::Int32Pairs ? " int32 pairs" : " device path"));
}
BENCHMARK(BM_CellFeaturePassBuild)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("int32_pairs")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

void BM_CellFeaturesCpu(benchmark::State& state) {
  const auto& pts = scan().points;
  double t0 = process_cpu_ms();
  for (auto _ : state) benchmark::DoNotOptimize(vkt::grid::compute_cell_features_cpu(pts, kGrid));
  state.counters["process_cpu_ms"] = (process_cpu_ms() - t0) / double(state.iterations());
  state.counters["points"] = double(pts.size());
  state.SetLabel("cpu reference, 1 thread");
}
BENCHMARK(BM_CellFeaturesCpu)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(1.0);

}  // namespace

BENCHMARK_MAIN();
