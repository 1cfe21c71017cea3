// SPDX-License-Identifier: Apache-2.0
// Pipeline A's sweeps and whole path on the current device (VK_ICD_FILENAMES picks lavapipe):
//   BM_Sweeps/fast, BM_Sweeps/naive   100 sweeps of the 4-colour schedule on a 200 x 200 field
//                                     (the feature energies of a simulated rural scan), one
//                                     submission each; gibbs_chromatic vs the naive
//                                     one-invocation-per-cell gibbs_naive, same labels.
//   BM_SweepKernels/kernel:K/side:N  100 sweeps (fixed schedule) on N x N (200: the field above,
//                                     800: it repeated 4 x 4), kernel 0 gibbs_chromatic, 1
//                                     gibbs_tiled T 16 k 2 (the default tiling), 2 T 16 k 1,
//                                     3 T 32 k 1, 4 T 8 k 2; counters dispatches, barriers.
//   BM_ScanToLabels/cpu:0, /cpu:1     TerrainClassifier::classify on Vulkan and on the CPU
//                                     reference path: a ~120k-point scan in memory -> labels in
//                                     memory, 200 x 200 cells, 100 sweeps, 60 timed scans (the
//                                     67 ms target: mean and max_ms; also median_ms, first_ms).
// Every benchmark checks its labels against the CPU reference before timing.
// Run: build/bin/bench_mrf --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <map>
#include <memory>
#include <stdexcept>

#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/mrf/gibbs.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "runtime/vkt.h"

namespace {

using namespace vkt;

// CPU time of the whole process (every thread: lavapipe's workers included), ms. On this shared
// machine it is disturbed far less by other work than wall time.
double process_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

Context& context() {
  static auto ctx = std::make_unique<Context>();
  return *ctx;
}

const sim::SimulatedScan& rural_scan() {
  static sim::SimulatedScan scan = [] {
    sim::ScanSimOptions o;
    o.azimuth_steps = 2300;  // ~120k returns
    return sim::simulate_scan(o);
  }();
  return scan;
}

mrf::MrfOptions fixed_100_sweeps() {
  mrf::MrfOptions o;
  o.schedule.tmin = 0.0f;
  o.schedule.max_sweeps = 100;
  return o;
}

const mrf::EnergyField& field() {
  static mrf::EnergyField f = [] {
    auto cf = grid::compute_cell_features_cpu(rural_scan().points, grid::GridSpec{});
    mrf::FeatureGrid g{cf.rows, cf.cols, cf.features, cf.values};
    return mrf::feature_energy_cpu(g, mrf::energy_model_from(grid::ClassModel::builtin()));
  }();
  return f;
}

// Records the initial copy and `pass`'s whole schedule once and times its resubmissions; counters
// cpu_ms (process CPU per run, lavapipe's threads included) and the recording's dispatches and
// barriers (per 100-sweep schedule: the initial copy and the schedule's dispatches).
void time_recorded_schedule(benchmark::State& state, Context& ctx, const mrf::EnergyField& f,
                            mrf::GibbsPass& pass) {
  Buffer<float> ef(ctx, f.ef);
  std::vector<uint32_t> wide(f.initial.begin(), f.initial.end());
  Buffer<uint32_t> initial(ctx, wide), labels(ctx, wide.size());
  CommandList list(ctx);
  list.begin();
  list.copy(initial, labels);
  pass.record(list, ef, labels);
  list.end();
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) list.run();
  state.counters["cpu_ms"] = (process_cpu_ms() - cpu0) / double(state.iterations());
  state.counters["dispatches"] = double(list.dispatch_count());
  state.counters["barriers"] = double(list.barrier_count());
}

void BM_Sweeps(benchmark::State& state) {
  auto& ctx = context();
  const auto& f = field();
  auto kernel = state.range(0) == 0 ? mrf::GibbsKernel::Fast : mrf::GibbsKernel::Naive;
  auto o = fixed_100_sweeps();
  // Check against the CPU reference first.
  auto cpu = f.initial, gpu = f.initial;
  mrf::gibbs_cpu(f, cpu, o);
  mrf::gibbs_vulkan(ctx, f, gpu, o, nullptr, kernel);
  if (cpu != gpu) {
    state.SkipWithError("labels differ from the CPU reference");
    return;
  }
  mrf::GibbsPass pass(ctx, f.rows, f.cols, o, kernel);
  time_recorded_schedule(state, ctx, f, pass);
  state.counters["ms_per_sweep"] =
      benchmark::Counter(double(pass.planned_sweeps()) * double(state.iterations()) * 1e-3,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(kernel == mrf::GibbsKernel::Fast ? "gibbs_chromatic" : "gibbs_naive") +
                 " on " + ctx.info().name);
}
BENCHMARK(BM_Sweeps)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("naive")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// The 200 x 200 field, or it repeated 4 x 4 (800 x 800).
const mrf::EnergyField& field_of(int side) {
  if (side == 200) return field();
  static mrf::EnergyField big = [] {
    const auto& f = field();
    mrf::EnergyField b;
    b.rows = b.cols = 4 * f.rows;
    b.ef.resize(size_t(b.rows) * size_t(b.cols) * 4);
    b.initial.resize(size_t(b.rows) * size_t(b.cols));
    for (int y = 0; y < b.rows; ++y)
      for (int x = 0; x < b.cols; ++x) {
        size_t from = size_t(y % f.rows) * size_t(f.cols) + size_t(x % f.cols);
        size_t to = size_t(y) * size_t(b.cols) + size_t(x);
        b.initial[to] = f.initial[from];
        std::copy_n(f.ef.data() + from * 4, 4, b.ef.data() + to * 4);
      }
    return b;
  }();
  if (side != big.rows) throw std::invalid_argument("bench_mrf: side must be 200 or 800");
  return big;
}

// gibbs_chromatic against gibbs_tiled (tilings below), same field, same 100 sweeps, labels
// checked against the CPU reference first.
void BM_SweepKernels(benchmark::State& state) {
  auto& ctx = context();
  const auto& f = field_of(int(state.range(1)));
  struct Variant {
    mrf::GibbsKernel kernel;
    mrf::GibbsTiling tiling;
    const char* name;
  };
  static const Variant variants[] = {{mrf::GibbsKernel::Fast, {}, "gibbs_chromatic"},
                                     {mrf::GibbsKernel::Tiled, {16, 2}, "gibbs_tiled T16 k2"},
                                     {mrf::GibbsKernel::Tiled, {16, 1}, "gibbs_tiled T16 k1"},
                                     {mrf::GibbsKernel::Tiled, {32, 1}, "gibbs_tiled T32 k1"},
                                     {mrf::GibbsKernel::Tiled, {8, 2}, "gibbs_tiled T8 k2"}};
  const Variant& v = variants[state.range(0)];
  auto o = fixed_100_sweeps();
  mrf::GibbsPass pass(ctx, f.rows, f.cols, o, v.kernel, v.tiling);
  if (pass.kernel() != v.kernel) {
    state.SkipWithError("the tiling does not fit this device's shared memory");
    return;
  }
  static std::map<int, std::vector<uint8_t>> reference;  // the CPU's labels, per side
  auto& cpu = reference[f.rows];
  if (cpu.empty()) {
    cpu = f.initial;
    mrf::gibbs_cpu(f, cpu, o);
  }
  auto gpu = f.initial;
  mrf::gibbs_vulkan(ctx, f, gpu, o, nullptr, v.kernel, v.tiling);
  if (cpu != gpu) {
    state.SkipWithError("labels differ from the CPU reference");
    return;
  }
  time_recorded_schedule(state, ctx, f, pass);
  state.counters["shared_bytes"] = double(pass.tiled().shared_bytes);
  state.SetLabel(std::string(v.name) + " on " + ctx.info().name);
}
BENCHMARK(BM_SweepKernels)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {200, 800}})
    ->ArgNames({"kernel", "side"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(1.0);

// Arg 0: Vulkan, 1: the CPU reference path (Feature sweeps), same scan, same schedule. Every
// iteration is timed on its own: median_ms, max_ms over the iterations (>= 50), and first_ms =
// the first classify() of a freshly constructed classifier (the constructor warms it up).
void BM_ScanToLabels(benchmark::State& state) {
  auto& ctx = context();
  const auto& scan = rural_scan();
  const bool cpu_path = state.range(0) == 1;
  mrf::ClassifierOptions o;
  o.mrf = fixed_100_sweeps();
  o.max_points = scan.points.size();
  auto t_construct = std::chrono::steady_clock::now();
  mrf::TerrainClassifier classifier(cpu_path ? nullptr : &ctx, grid::ClassModel::builtin(), o);
  auto t_first = std::chrono::steady_clock::now();
  auto a = classifier.classify(scan.points).labels;
  double first_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_first).count();
  double construct_ms = std::chrono::duration<double, std::milli>(t_first - t_construct).count();
  if (!cpu_path) {
    std::vector<uint8_t> got(a.begin(), a.end());
    mrf::TerrainClassifier reference(nullptr, grid::ClassModel::builtin(), o);
    auto b = reference.classify(scan.points).labels;
    size_t same = 0;
    for (size_t i = 0; i < got.size(); ++i) same += got[i] == b[i];
    if (double(same) < 0.995 * double(got.size())) {
      state.SkipWithError("labels differ from the CPU reference on more than 0.5 % of the cells");
      return;
    }
  }
  std::vector<double> times;
  std::vector<mrf::ScanTimings> passes;  // per scan, to see which pass makes the maximum
  times.reserve(state.max_iterations);
  passes.reserve(state.max_iterations);
  const double cpu0 = process_cpu_ms();
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    const auto& r = classifier.classify(scan.points);
    benchmark::DoNotOptimize(r.labels.data());
    times.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    passes.push_back(r.timings);
  }
  state.counters["cpu_ms"] = (process_cpu_ms() - cpu0) / double(state.iterations());
  const size_t worst = size_t(std::max_element(times.begin(), times.end()) - times.begin());
  auto median_of = [&](auto pick) {
    std::vector<double> v;
    for (const auto& p : passes) v.push_back(pick(p));
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  // Per pass: the median over the scans and the value in the slowest scan (GPU passes from
  // timestamps; "rest" = total - features - energy - sweeps: upload, submit, wake-ups, wait,
  // download).
  auto rest = [](const mrf::ScanTimings& p) {
    return p.total_ms - p.features_ms - p.energy_ms - p.sweeps_ms;
  };
  state.counters["features_med"] = median_of([](const auto& p) { return p.features_ms; });
  state.counters["energy_med"] = median_of([](const auto& p) { return p.energy_ms; });
  state.counters["sweeps_med"] = median_of([](const auto& p) { return p.sweeps_ms; });
  state.counters["rest_med"] = median_of(rest);
  state.counters["features_worst"] = passes[worst].features_ms;
  state.counters["energy_worst"] = passes[worst].energy_ms;
  state.counters["sweeps_worst"] = passes[worst].sweeps_ms;
  state.counters["rest_worst"] = rest(passes[worst]);
  std::sort(times.begin(), times.end());
  state.counters["median_ms"] = times[times.size() / 2];
  state.counters["p90_ms"] = times[times.size() * 9 / 10];
  state.counters["max_ms"] = times.back();
  state.counters["first_ms"] = first_ms;
  state.counters["construct_ms"] = construct_ms;
  state.counters["points"] = double(scan.points.size());
  state.SetLabel(cpu_path ? std::string("cpu reference (feature sweeps)") : ctx.info().name);
}
BENCHMARK(BM_ScanToLabels)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("cpu")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(60);

}  // namespace

BENCHMARK_MAIN();
