// SPDX-License-Identifier: Apache-2.0
// The IRI of 10,000 profiles of 2,048 samples (0.25 m: 512 m each, 100 m segments), side by side
// in one run (issue 19):
//   BM_IriVulkan        iri_batch_vulkan: upload, one dispatch (one invocation per profile),
//                       download; the pipeline comes from the on-disk cache after the first run
//   BM_IriCpuReference  iri_batch_cpu, one thread, double
// The Vulkan result is checked against the CPU reference before it is timed.
// Run: VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json build/bin/bench_iri
//      --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>

#include "host/spectral/iri.h"

namespace {

using namespace vkt::spectral;

constexpr size_t kCount = 10000, kLength = 2048;
constexpr double kDx = 0.25;

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

// Random-walk profiles (steps of 1 mm rms: an IRI of a few m/km, a typical road).
const std::vector<float>& profiles() {
  static std::vector<float> x = [] {
    std::mt19937 rng(5);
    std::normal_distribution<float> step(0.0f, 0.001f);
    std::vector<float> v(kCount * kLength);
    for (size_t r = 0; r < kCount; ++r) {
      float h = 0;
      for (size_t i = 0; i < kLength; ++i) v[r * kLength + i] = h += step(rng);
    }
    return v;
  }();
  return x;
}

void BM_IriVulkan(benchmark::State& state) {
  auto cpu = iri_batch_cpu(profiles(), kLength, kDx);
  auto gpu = iri_batch_vulkan(context(), profiles(), kLength, kDx);
  for (size_t i = 0; i < cpu.size(); ++i)
    if (!(std::fabs(gpu[i] - cpu[i]) <= 1e-3 * cpu[i] + 1e-6))
      throw std::runtime_error("IRI: Vulkan disagrees with the CPU reference");
  for (auto _ : state)
    benchmark::DoNotOptimize(iri_batch_vulkan(context(), profiles(), kLength, kDx));
  state.SetLabel(context().info().name);
}
BENCHMARK(BM_IriVulkan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_IriCpuReference(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(iri_batch_cpu(profiles(), kLength, kDx));
  state.SetLabel("CPU reference, one thread");
}
BENCHMARK(BM_IriCpuReference)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
