// SPDX-License-Identifier: Apache-2.0
// Spectral passes on 4096 profiles of 512 samples (issue 5), side by side in one run:
//   BM_VulkanRealFft/P      the batched real FFT alone, resubmitted list (P: path, below)
//   BM_VulkanPsdPipeline    detrend + FFT + PSD + binning onto 0:150:0.5 (dx = 4 m / 512)
//   BM_FftwRealFft          FFTW 3 float r2c, one thread, plan_many with FFTW_MEASURE (peer only:
//                           FFTW is GPL and is linked into this benchmark, never the library)
//   BM_CpuReferencePsd      the CPU reference (Eigen FFT, double) of the whole pipeline
// Every result is checked against the CPU reference before it is timed.
// Run: VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json build/bin/bench_spectral
//      --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <fftw3.h>
#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "host/spectral/spectrum.h"

namespace {

using namespace vkt::spectral;

constexpr size_t kCount = 4096, kLength = 512;
constexpr double kDx = 4.0 / 512;

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

const std::vector<float>& profiles() {
  static std::vector<float> x = [] {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> d(-1.0f, 1.0f);
    std::vector<float> v(kCount * kLength);
    for (auto& e : v) e = d(rng);
    return v;
  }();
  return x;
}

SpectrumOptions options() { return {kDx, Detrend::Linear, Window::None, Scaling::Density}; }
BinGrid grid() { return BinGrid::parse("0:150:0.5"); }

// CPU seconds of the whole process, every thread (lavapipe's workers included): on the shared,
// loaded machine this is steadier than wall time. Reported per iteration as "cpu_ms_all".
double process_cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

template <class F>
void timed_loop(benchmark::State& state, F&& body) {
  double cpu0 = process_cpu_seconds();
  for (auto _ : state) body();
  double cpu = process_cpu_seconds() - cpu0;
  state.counters["cpu_ms_all"] = 1e3 * cpu / double(std::max<int64_t>(1, state.iterations()));
}

double rel_error(std::span<const float> got, std::span<const double> ref) {
  double num = 0, den = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    if (!std::isfinite(got[i])) return INFINITY;
    num += (got[i] - ref[i]) * (got[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  return std::sqrt(num / den);
}

std::vector<double> reference_fft_flat() {
  std::vector<double> xd(profiles().begin(), profiles().end());
  auto X = rfft_cpu(xd, kLength);
  std::vector<double> flat(2 * X.size());
  for (size_t i = 0; i < X.size(); ++i) flat[2 * i] = X[i].real(), flat[2 * i + 1] = X[i].imag();
  return flat;
}

void BM_VulkanRealFft(benchmark::State& state) {
  SpectrumPlan::Config cfg{kCount, kLength, options()};
  using Path = SpectrumPlan::Config::FftPath;
  const Path paths[] = {Path::Auto, Path::Shared, Path::Global, Path::PerInvocation,
                        Path::Registers};
  cfg.fft_path = paths[state.range(0)];
  SpectrumPlan plan(context(), cfg);
  std::vector<float> out(2 * kCount * spectrum_bins(kLength));
  plan.run_fft_only(profiles(), out);
  double err = rel_error(out, reference_fft_flat());
  if (!(err < 1e-5)) return state.SkipWithError("Vulkan FFT disagrees with the CPU reference");
  timed_loop(state, [&] { plan.resubmit(true); });
  state.counters["rel_error"] = err;
  state.SetLabel(context().info().name + " " + plan.fft_path_name());
}
// Arg 0: the default path for the device, 1: shared-memory Stockham, 2: global-memory stages,
// 3: one invocation per profile with private arrays, 4: one invocation per profile in registers.
BENCHMARK(BM_VulkanRealFft)
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Arg(3)
    ->Arg(4)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_VulkanPsdPipeline(benchmark::State& state) {
  SpectrumPlan::Config cfg{kCount, kLength, options()};
  cfg.bins = true;
  cfg.grid = grid();
  SpectrumPlan plan(context(), cfg);
  std::vector<float> out(kCount * plan.output_columns());
  plan.run(profiles(), out);
  auto ref = bin_spectrum_cpu(spectrum_cpu(profiles(), kLength, options()), kLength, kDx, grid());
  double err = rel_error(out, ref);
  if (!(err < 1e-5)) return state.SkipWithError("Vulkan PSD disagrees with the CPU reference");
  timed_loop(state, [&] { plan.resubmit(false); });
  state.counters["rel_error"] = err;
  state.SetLabel(context().info().name);
}
BENCHMARK(BM_VulkanPsdPipeline)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FftwRealFft(benchmark::State& state) {
  const int n = int(kLength), bins = int(spectrum_bins(kLength));
  float* in = fftwf_alloc_real(kCount * kLength);
  fftwf_complex* out = fftwf_alloc_complex(kCount * size_t(bins));
  fftwf_plan plan = fftwf_plan_many_dft_r2c(1, &n, int(kCount), in, nullptr, 1, n, out, nullptr, 1,
                                            bins, FFTW_MEASURE);  // MEASURE overwrites `in`
  std::copy(profiles().begin(), profiles().end(), in);
  fftwf_execute(plan);
  std::vector<float> flat(reinterpret_cast<float*>(out),
                          reinterpret_cast<float*>(out) + 2 * kCount * bins);
  double err = rel_error(flat, reference_fft_flat());
  if (!(err < 1e-5)) {
    state.SkipWithError("FFTW disagrees with the CPU reference");
  } else {
    timed_loop(state, [&] {
      fftwf_execute(plan);
      benchmark::ClobberMemory();
    });
    state.counters["rel_error"] = err;
  }
  fftwf_destroy_plan(plan);
  fftwf_free(in);
  fftwf_free(out);
  state.SetLabel("FFTW " + std::string(fftwf_version) + " 1 thread FFTW_MEASURE");
}
BENCHMARK(BM_FftwRealFft)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CpuReferencePsd(benchmark::State& state) {
  for (auto _ : state) {
    auto p = bin_spectrum_cpu(spectrum_cpu(profiles(), kLength, options()), kLength, kDx, grid());
    benchmark::DoNotOptimize(p.data());
  }
  state.SetLabel("Eigen FFT, double, 1 thread");
}
BENCHMARK(BM_CpuReferencePsd)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
