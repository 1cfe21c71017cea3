// SPDX-License-Identifier: Apache-2.0
// GLCM + Haralick features, Vulkan pipeline against the CPU reference, in one run (issue 6):
//   BM_GlcmImage_{Vulkan,Cpu}/L     one 640 x 480 image (002's camera), 4 angles (d = 1,
//                                   symmetric), all twenty features, L = 256 and 32 levels
//   BM_GlcmPatches_{Vulkan,Cpu}/L   1,000 patches of 64 x 64, 4 angles, all features, L = 32
//                                   (at 256 levels Vulkan took ~60 s on lavapipe: left out)
// Vulkan timings are wall-clock per call of GlcmVulkan::run (upload, counting, normalisation,
// features, download; buffers allocated once, as a robot would), real time. Every benchmark
// first checks the Vulkan features against the CPU reference (1e-5 normwise per feature,
// cluster shade included; its error is also reported on its own).
// VKT_BENCH_PROFILE=1: per-pass table, median / minimum wall and process CPU time of the row and
// private counting methods, interleaved (VKT_BENCH_REPS runs each, default 40), on stderr.
// VKT_GLCM_COUNT=atomic|private|rows forces the counting method of the timed pipeline.
// Target (issue 6): BM_GlcmImage_Vulkan/256 <= 10 ms on lavapipe.
// Run: bin/bench_texture --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <random>
#include <chrono>
#include <sys/resource.h>
#include <set>
#include <utility>
#include <string>

#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"

namespace {

using namespace vkt::texture;

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

// Camera-like texture: smooth random walks along rows plus pixel noise, uint8, quantised.
LevelBatch texture_batch(size_t count, int h, int w, int levels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<uint8_t> raw(count * size_t(h) * w);
  for (size_t n = 0; n < count; ++n)
    for (int y = 0; y < h; ++y) {
      double walk = u(rng);
      for (int x = 0; x < w; ++x) {
        walk = std::clamp(walk + 0.1 * (u(rng) - 0.5), 0.0, 1.0);
        raw[(n * h + y) * size_t(w) + x] =
            uint8_t(std::min(255.0, 255.0 * (0.7 * walk + 0.3 * u(rng))));
      }
    }
  return quantize_u8(raw, count, h, w, levels);
}

GlcmOptions four_angles() {
  std::vector<int> d = {1};
  std::vector<double> a = {0, 45, 90, 135};
  return GlcmOptions{offsets_from(d, a), true, false};
}

// CPU time of the whole process (lavapipe's worker threads included), ms: steadier than wall
// time on the shared VM.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Per-feature normwise relative error of `gpu` against the double reference; the worst over
// all features but cluster shade, which is reported on its own: on near-symmetric textures it
// is a small difference of large terms (float32 sums lost ~5e-5 of it before the float-float
// moments). Both must stay below 1e-5.
struct Errors {
  double worst = 0, shade = 0;
  std::string worst_name;
};
Errors feature_errors(const std::vector<float>& gpu, const std::vector<double>& ref) {
  size_t rows = ref.size() / kFeatureCount;
  Errors e;
  for (int f = 0; f < kFeatureCount; ++f) {
    double num = 0, den = 0;
    for (size_t r = 0; r < rows; ++r) {
      double g = gpu[r * kFeatureCount + f], c = ref[r * kFeatureCount + f];
      if (std::isnan(g)) num = INFINITY;
      num += (g - c) * (g - c);
      den += c * c;
    }
    double err = den > 0 ? std::sqrt(num / den) : std::sqrt(num);
    if (f == kClusterShade) {
      e.shade = err;
    } else if (!(err <= e.worst)) {
      e.worst = err;
      e.worst_name = feature_names()[f];
    }
  }
  return e;
}

void run_vulkan(benchmark::State& state, size_t count, int h, int w) {
  const int L = int(state.range(0));
  auto batch = texture_batch(count, h, w, L, 42);
  auto opt = four_angles();
  auto conv = paper_conventions();
  CountMethod method = CountMethod::Auto;
  if (const char* m = std::getenv("VKT_GLCM_COUNT")) {  // atomic | private | rows (default: auto)
    method = std::string(m) == "atomic"    ? CountMethod::Atomic
             : std::string(m) == "private" ? CountMethod::Private
                                           : CountMethod::Rows;
  }
  GlcmVulkan gpu(context(), count, h, w, L, opt, conv, GlcmVulkan::kChunkBytes, method);
  auto got = gpu.run(batch);
  Errors err = feature_errors(got, features_cpu(glcm_cpu(batch, opt), L, conv));
  if (!(err.worst < 1e-5) || !(err.shade < 1e-5)) {
    state.SkipWithError(("Vulkan disagrees with the CPU reference: " + err.worst_name + " " +
                         std::to_string(err.worst) + ", cluster_shade " + std::to_string(err.shade))
                            .c_str());
    return;
  }
  static std::set<std::string> profiled;
  if (std::getenv("VKT_BENCH_PROFILE") &&
      profiled.insert(std::to_string(count) + "/" + std::to_string(L)).second) {
    // Per-pass means over 20 runs of each counting method, interleaved, on stderr (once per
    // benchmark).
    std::vector<std::pair<const char*, CountMethod>> methods = {{"rows", CountMethod::Rows},
                                                                {"private", CountMethod::Private}};
    std::vector<std::unique_ptr<GlcmVulkan>> pipes;
    std::vector<vkt::Profiler> profilers(methods.size());
    for (auto& m : methods)
      pipes.push_back(std::make_unique<GlcmVulkan>(context(), count, h, w, L, opt, conv,
                                                   GlcmVulkan::kChunkBytes, m.second));
    const int reps = std::getenv("VKT_BENCH_REPS") ? std::atoi(std::getenv("VKT_BENCH_REPS")) : 40;
    std::vector<std::vector<double>> cpu(methods.size()), wall(methods.size());
    for (int rep = 0; rep < reps; ++rep)
      for (size_t k = 0; k < methods.size(); ++k) {
        double c0 = process_cpu_ms();
        auto t0 = std::chrono::steady_clock::now();
        pipes[k]->run(batch, &profilers[k]);
        wall[k].push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        cpu[k].push_back(process_cpu_ms() - c0);
      }
    for (size_t k = 0; k < methods.size(); ++k) {
      std::cerr << count << " x " << h << " x " << w << " L " << L
                << " counting: " << methods[k].first << "  median wall " << median(wall[k])
                << " ms (min " << *std::min_element(wall[k].begin(), wall[k].end())
                << "), process CPU " << median(cpu[k]) << " ms (min "
                << *std::min_element(cpu[k].begin(), cpu[k].end()) << ")\n";
      profilers[k].print_table(std::cerr);
    }
  }
  for (auto _ : state) benchmark::DoNotOptimize(gpu.run(batch));
  state.counters["max_rel_err"] = err.worst;
  state.counters["shade_rel_err"] = err.shade;
  state.counters["matrices"] = double(gpu.matrix_count());
  state.SetLabel(context().info().name);
}

void run_cpu(benchmark::State& state, size_t count, int h, int w) {
  const int L = int(state.range(0));
  auto batch = texture_batch(count, h, w, L, 42);
  auto opt = four_angles();
  auto conv = paper_conventions();
  for (auto _ : state) benchmark::DoNotOptimize(features_cpu(glcm_cpu(batch, opt), L, conv));
  state.SetLabel("cpu reference (1 thread, double)");
}

void BM_GlcmImage_Vulkan(benchmark::State& s) { run_vulkan(s, 1, 480, 640); }
void BM_GlcmImage_Cpu(benchmark::State& s) { run_cpu(s, 1, 480, 640); }
void BM_GlcmPatches_Vulkan(benchmark::State& s) { run_vulkan(s, 1000, 64, 64); }
void BM_GlcmPatches_Cpu(benchmark::State& s) { run_cpu(s, 1000, 64, 64); }

BENCHMARK(BM_GlcmImage_Vulkan)->Arg(256)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlcmImage_Cpu)->Arg(256)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlcmPatches_Vulkan)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlcmPatches_Cpu)->Arg(32)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
