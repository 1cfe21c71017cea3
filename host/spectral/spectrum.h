// SPDX-License-Identifier: Apache-2.0
// Spectral features of profiles (seed 001 Sec. 2.1.4, 2.3.3; seed 002 Sec. 2.2.1): detrend,
// optional Hann window, real FFT, one-sided PSD (or |Y|), and the PSD averaged onto a
// frequency grid. CPU reference (Eigen's FFT, double) and the Vulkan passes side by side:
//
//   shaders/spectrum_detrend.comp   least-squares line (or mean) removal, window      one group /
//   profile shaders/spectrum_detrend_lane.comp, spectrum_fft_r2c_lane.comp  the same, one
//   invocation per profile (CPU
//                          devices, where invocations are SIMD lanes)
//   shaders/spectrum_fft_r2c.comp   real FFT of length L through a complex FFT of L/2 (Stockham,
//                          radix 4 with one radix-2 stage, in shared memory) and a post-twiddle
//   shaders/spectrum_fft_stage.comp one Stockham stage in global memory (lengths whose L/2 complex
//   shaders/spectrum_fft_post.comp  values do not fit in shared memory), then the post-twiddle
//   shaders/spectrum_psd.comp       |X|^2 scaled to a density (or |X|)
//   shaders/spectrum_psd_bin.comp   average onto the grid
//
// Conventions (they match scipy.signal.periodogram(x, fs=1/dx, window, detrend, 'density')):
//   * profiles: N x L row-major float32, samples dx metres apart; spectrum: N x (L/2+1),
//     bin k at frequency k / (L dx) cycles/m (L even; odd L is CPU only: floor(L/2)+1 bins).
//   * detrend 'linear': least-squares line a + b n removed (002: slope and DC); 'mean': mean
//     removed; 'none'. The detrend comes before the window, as in scipy.
//   * window 'hann' is the periodic Hann w[n] = 0.5 - 0.5 cos(2 pi n / L) (scipy's
//     get_window('hann', L), fftbins=True).
//   * density: P[k] = c_k |X[k]|^2 dx / sum(w^2), c_k = 2 except DC and (L even) Nyquist,
//     where c_k = 1. Units m^2 / (cycles/m); sum_k P[k] df = mean(w^2 y^2) / mean(w^2)
//     (Parseval, df = 1/(L dx)).
//   * magnitude: |X[k]|, X[k] = sum_n w[n] y[n] e^{-2 pi i k n / L}, unnormalised as numpy's
//     abs(rfft(y)): 002's x_f.
//   * grid start:stop:step: band b = [start + b step, start + (b+1) step), b < floor((stop -
//     start) / step) (whole bands). A band holding bins gets their mean. A band holding none (bins
//     wider than the step: short lateral scans) gets the spectrum linearly interpolated at its
//     centre; a band whose centre lies above the Nyquist frequency gets 0 (no power measured
//     there).
#pragma once
#include <complex>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::spectral {

enum class Detrend { None = 0, Mean = 1, Linear = 2 };
enum class Window { None = 0, Hann = 1 };
enum class Scaling { Density = 0, Magnitude = 1 };

Detrend parse_detrend(const std::string& name);  // linear | mean | constant | none
Window parse_window(const std::string& name);    // hann | none
Scaling parse_scaling(const std::string& name);  // density | magnitude

struct SpectrumOptions {
  double dx = 1.0;  // sample spacing, metres (fs = 1/dx samples per metre)
  Detrend detrend = Detrend::Linear;
  Window window = Window::None;
  Scaling scaling = Scaling::Density;
};

// Frequency grid start:stop:step in cycles/m.
struct BinGrid {
  double start = 0, stop = 0, step = 1;
  size_t count() const;
  static BinGrid parse(const std::string& text);  // "0:150:0.5"; throws on a bad grid
};

// How one band of a grid is formed from the spectrum (the rule above, computed once on the
// host in double and shared by the CPU reference and the shader).
struct BandRule {
  uint32_t first;  // first spectrum bin in the band
  uint32_t count;  // bins in the band; 0: interpolate (or zero, when lo == kNoBin)
  uint32_t lo;     // interpolation: (1 - weight) S[lo] + weight S[lo + 1]
  float weight;
};
inline constexpr uint32_t kNoBin = 0xffffffffu;
std::vector<BandRule> band_rules(const BinGrid& grid, size_t length, double dx);

size_t spectrum_bins(size_t length);  // L/2 + 1
std::vector<double> window_weights(Window window, size_t length);

// ---- CPU reference (double) ------------------------------------------------------------
// Detrended and windowed profiles, N x L.
std::vector<double> detrend_window_cpu(std::span<const float> profiles, size_t length,
                                       Detrend detrend, Window window);
// One-sided spectrum of each row, N x (L/2+1).
std::vector<std::complex<double>> rfft_cpu(std::span<const double> rows, size_t length);
// Detrend, window, FFT, density or magnitude: N x (L/2+1).
std::vector<double> spectrum_cpu(std::span<const float> profiles, size_t length,
                                 const SpectrumOptions& options);
// N x bins_per_row -> N x grid.count().
std::vector<double> bin_spectrum_cpu(std::span<const double> spectrum, size_t length, double dx,
                                     const BinGrid& grid);

// ---- Vulkan ------------------------------------------------------------------------------
// True when the Vulkan passes take this length: a power of two in [8, 8192].
bool vulkan_length_supported(size_t length);

// A planned batch: buffers, kernels and one recorded command list for `count` profiles of
// `length` samples, reused across runs (no allocation per run).
class SpectrumPlan {
 public:
  struct Config {
    size_t count = 0, length = 0;
    SpectrumOptions options;
    bool bins = false;  // average onto `grid`
    BinGrid grid;
    // Auto: on CPU devices (lavapipe: invocations are SIMD lanes, and barriers, workgroups and
    // memory accesses with computed indices are costly) one invocation per profile for
    // L <= 1024: Registers (fully unrolled, detrend + FFT + PSD fused in one pass) up to
    // L = 512, PerInvocation (private arrays, separate passes) for 1024. Else the shared-memory
    // Stockham FFT when L/2 complex values fit in shared memory, else global-memory stages.
    // Registers asked for L = 1024 runs PerInvocation.
    enum class FftPath { Auto, Shared, Global, PerInvocation, Registers } fft_path = FftPath::Auto;
    bool poison = false;  // tests: fill every intermediate and output with NaN before a run
  };
  SpectrumPlan(Context& ctx, const Config& config);
  ~SpectrumPlan();
  SpectrumPlan(const SpectrumPlan&) = delete;
  SpectrumPlan& operator=(const SpectrumPlan&) = delete;

  size_t output_columns() const;      // grid.count() or L/2+1
  const char* fft_path_name() const;  // "shared", "global", "per-invocation" or "registers"
  // profiles: count x length; out: count x output_columns().
  void run(std::span<const float> profiles, std::span<float> out, Profiler* profiler = nullptr);
  // The FFT alone on the uploaded profiles (no detrend, window or PSD): count x (L/2+1)
  // complex values as interleaved (re, im) floats. For tests and the benchmark.
  void run_fft_only(std::span<const float> profiles, std::span<float> out_complex,
                    Profiler* profiler = nullptr);
  // Resubmits the last recorded list without uploads or downloads (benchmark timing).
  void resubmit(bool fft_only);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot helpers: plan, run, download.
std::vector<float> spectrum_vulkan(Context& ctx, std::span<const float> profiles, size_t length,
                                   const SpectrumOptions& options, Profiler* profiler = nullptr);
std::vector<float> binned_spectrum_vulkan(Context& ctx, std::span<const float> profiles,
                                          size_t length, const SpectrumOptions& options,
                                          const BinGrid& grid, Profiler* profiler = nullptr);

}  // namespace vkt::spectral
