// GLCM + Haralick features, Vulkan pipeline against the CPU reference, in one run (issue 6):
//   BM_GlcmImage_{Vulkan,Cpu}/L     one 640 x 480 image (002's camera), 4 angles (d = 1,
//                                   symmetric), all twenty features, L = 256 and 32 levels
//   BM_GlcmPatches_{Vulkan,Cpu}/L   1,000 patches of 64 x 64, 4 angles, all features
// Vulkan timings are wall-clock per call of GlcmVulkan::run (upload, counting, normalisation,
// features, download; buffers allocated once, as a robot would), real time. Every benchmark
// first checks the Vulkan features against the CPU reference (1e-5 normwise per feature).
// Target (issue 6): BM_GlcmImage_Vulkan/256 <= 10 ms on lavapipe.
// Run: bin/bench_texture --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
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
        raw[(n * h + y) * size_t(w) + x] = uint8_t(std::min(255.0, 255.0 * (0.7 * walk + 0.3 * u(rng))));
      }
    }
  return quantize_u8(raw, count, h, w, levels);
}

GlcmOptions four_angles() {
  std::vector<int> d = {1};
  std::vector<double> a = {0, 45, 90, 135};
  return GlcmOptions{offsets_from(d, a), true, false};
}

// Worst per-feature normwise relative error of `gpu` against the double reference.
double worst_feature_error(const std::vector<float>& gpu, const std::vector<double>& ref,
                           std::string* worst_name) {
  size_t rows = ref.size() / kFeatureCount;
  double worst = 0;
  for (int f = 0; f < kFeatureCount; ++f) {
    double num = 0, den = 0;
    for (size_t r = 0; r < rows; ++r) {
      double g = gpu[r * kFeatureCount + f], c = ref[r * kFeatureCount + f];
      if (std::isnan(g)) return INFINITY;
      num += (g - c) * (g - c);
      den += c * c;
    }
    double e = den > 0 ? std::sqrt(num / den) : std::sqrt(num);
    if (e > worst) *worst_name = feature_names()[f];
    worst = std::max(worst, e);
  }
  return worst;
}

void run_vulkan(benchmark::State& state, size_t count, int h, int w) {
  const int L = int(state.range(0));
  auto batch = texture_batch(count, h, w, L, 42);
  auto opt = four_angles();
  auto conv = paper_conventions();
  GlcmVulkan gpu(context(), count, h, w, L, opt, conv);
  auto got = gpu.run(batch);
  std::string worst;
  double err = worst_feature_error(got, features_cpu(glcm_cpu(batch, opt), L, conv), &worst);
  if (!(err < 1e-5)) {
    state.SkipWithError(("Vulkan disagrees with the CPU reference: " + worst + " " + std::to_string(err)).c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(gpu.run(batch));
  state.counters["max_rel_err"] = err;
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
BENCHMARK(BM_GlcmPatches_Vulkan)->Arg(32)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_GlcmPatches_Cpu)->Arg(32)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
