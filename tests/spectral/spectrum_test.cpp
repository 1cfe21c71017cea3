// SPDX-License-Identifier: Apache-2.0
// Spectral passes: the CPU reference against closed forms (sinusoid peak, white-noise level,
// Parseval), and the Vulkan passes against the CPU reference on random profiles for every
// power-of-two length 8..8192, shared-memory and global-memory FFTs, poisoned outputs.
// Shaders exercised against their CPU reference here: spectrum_detrend, spectrum_detrend_lane,
// spectrum_fft_r2c, spectrum_fft_r2c_lane, spectrum_fft_r2c_reg, spectrum_fft_stage,
// spectrum_fft_post, spectrum_psd, spectrum_psd_reg, spectrum_psd_bin, spectrum_psd_bin_lane.
// Shaders exercised against their CPU reference here: detrend, detrend_lane, fft_r2c, fft_r2c_lane,
// fft_r2c_reg, fft_stage, fft_post, psd, psd_reg, psd_bin, psd_bin_lane.
#include "host/spectral/spectrum.h"

#include <cmath>
#include <numbers>

#include "tests/support/vk_test.h"

namespace vkt::spectral {
namespace {

using std::numbers::pi;

std::vector<float> sinusoid(size_t length, double dx, double freq, double amp, double offset = 0,
                            double slope = 0) {
  std::vector<float> x(length);
  for (size_t n = 0; n < length; ++n) {
    x[n] = float(offset + slope * double(n) + amp * std::sin(2 * pi * freq * double(n) * dx + 0.3));
  }
  return x;
}

TEST(SpectrumCpu, SinusoidPeakIsHalfSquaredAmplitudeOverBinWidth) {
  const size_t L = 256;
  const double dx = 0.02, df = 1.0 / (L * dx), amp = 0.7;
  const size_t k0 = 37;
  // A line (offset + slope) on top: the linear detrend must remove it entirely.
  auto x = sinusoid(L, dx, k0 * df, amp, 3.0, 0.01);
  SpectrumOptions o;
  o.dx = dx;
  auto P = spectrum_cpu(x, L, o);
  ASSERT_EQ(P.size(), L / 2 + 1);
  EXPECT_NEAR(P[k0], amp * amp / 2 / df, 1e-3 * amp * amp / 2 / df);
  double elsewhere = 0;
  for (size_t k = 0; k < P.size(); ++k) elsewhere += k == k0 ? 0 : P[k];
  // The float input and the detrend of a sinusoid leave a small residue only.
  EXPECT_LT(elsewhere * df, 1e-3 * amp * amp / 2);
  // Magnitude: |X[k0]| = amp L / 2.
  o.scaling = Scaling::Magnitude;
  EXPECT_NEAR(spectrum_cpu(x, L, o)[k0], amp * L / 2, 1e-3 * amp * L / 2);
}

TEST(SpectrumCpu, WhiteNoiseLevelIsTwiceVarianceTimesDx) {
  const size_t L = 512, rows = 200;
  const double dx = 0.01;
  auto x = test::random_floats(L * rows, 11);  // uniform [-1, 1]: variance 1/3
  SpectrumOptions o;
  o.dx = dx;
  o.detrend = Detrend::None;
  auto P = spectrum_cpu(x, L, o);
  double mean = 0;
  size_t n = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    size_t k = i % (L / 2 + 1);
    if (k == 0 || k == L / 2) continue;
    mean += P[i];
    ++n;
  }
  mean /= double(n);
  EXPECT_NEAR(mean, 2.0 / 3.0 * dx, 0.02 * 2.0 / 3.0 * dx);
}

double parseval_ratio(std::span<const float> x, std::span<const double> P, size_t L, double dx,
                      Detrend d, Window w) {
  auto y = detrend_window_cpu(x, L, d, w);
  auto win = window_weights(w, L);
  double sw2 = 0, sy2 = 0, sp = 0;
  for (double v : win) sw2 += v * v;
  for (size_t n = 0; n < L; ++n) sy2 += y[n] * y[n];
  for (size_t k = 0; k < L / 2 + 1; ++k) sp += P[k];
  double df = 1.0 / (L * dx);
  return sp * df / (sy2 / sw2);
}

TEST(SpectrumCpu, ParsevalHoldsForEveryWindowAndDetrend) {
  for (size_t L : {8u, 100u, 257u, 1024u}) {
    auto x = test::random_floats(L, uint32_t(L));
    for (Window w : {Window::None, Window::Hann}) {
      for (Detrend d : {Detrend::None, Detrend::Mean, Detrend::Linear}) {
        SpectrumOptions o{0.05, d, w, Scaling::Density};
        auto P = spectrum_cpu(x, L, o);
        EXPECT_NEAR(parseval_ratio(x, P, L, 0.05, d, w), 1.0, 1e-12) << "L " << L;
      }
    }
  }
}

TEST(SpectrumCpu, LinearDetrendMatchesLeastSquaresFit) {
  // scipy.signal.detrend(type='linear'): the residual is orthogonal to 1 and n.
  auto x = test::random_floats(33, 5);
  auto y = detrend_window_cpu(x, 33, Detrend::Linear, Window::None);
  double s0 = 0, s1 = 0;
  for (size_t n = 0; n < 33; ++n) s0 += y[n], s1 += double(n) * y[n];
  EXPECT_NEAR(s0, 0, 1e-12);
  EXPECT_NEAR(s1, 0, 1e-10);
}

TEST(SpectrumCpu, HannIsPeriodic) {
  auto w = window_weights(Window::Hann, 8);
  EXPECT_DOUBLE_EQ(w[0], 0.0);
  EXPECT_NEAR(w[4], 1.0, 1e-15);
  EXPECT_NEAR(w[2], 0.5, 1e-15);
}

TEST(BinGrid, ParsesAndRejects) {
  auto g = BinGrid::parse("0:150:0.5");
  EXPECT_EQ(g.count(), 300u);
  EXPECT_EQ(BinGrid::parse("0:35:0.1").count(), 350u);
  for (const char* bad : {"", "0:1", "a:1:0.1", "0:1:0", "1:0:0.1", "0:1:-1", "0:1:2", "-1:1:0.5",
                          "0:nan:0.1", "0:1:0.1x"}) {
    EXPECT_THROW(BinGrid::parse(bad), std::invalid_argument) << bad;
  }
}

TEST(BinGrid, BandsAverageBinsInterpolateEmptyOnesAndZeroAboveNyquist) {
  // L = 16, dx = 0.1: df = 0.625, Nyquist 5 cycles/m, bins at 0, 0.625, 1.25, ...
  const size_t L = 16;
  std::vector<double> s(L / 2 + 1);
  for (size_t k = 0; k < s.size(); ++k) s[k] = double(k * k + 1);
  auto out = bin_spectrum_cpu(s, L, 0.1, BinGrid::parse("0:6:1.5"));
  ASSERT_EQ(out.size(), 4u);
  EXPECT_DOUBLE_EQ(out[0], (s[0] + s[1] + s[2]) / 3);  // [0, 1.5): 0, 0.625, 1.25
  EXPECT_DOUBLE_EQ(out[1], (s[3] + s[4]) / 2);         // [1.5, 3): 1.875, 2.5
  EXPECT_DOUBLE_EQ(out[3], s[8]);                      // [4.5, 6): 5.0 (Nyquist)
  // Bands narrower than df: interpolated at the centre; above Nyquist: 0.
  auto fine = bin_spectrum_cpu(s, L, 0.1, BinGrid::parse("0.7:5.4:0.1"));
  // [0.7, 0.8): centre 0.75 = bin 1.2
  EXPECT_NEAR(fine[0], 0.8 * s[1] + 0.2 * s[2], 1e-6);  // weight is a float
  EXPECT_EQ(fine.back(), 0.0);                          // [5.3, 5.4) beyond Nyquist
}

// ---- Vulkan ------------------------------------------------------------------------------

class SpectrumVulkan : public test::VulkanTest {};

std::vector<float> run_plan(Context& ctx, SpectrumPlan::Config cfg, std::span<const float> x) {
  cfg.poison = true;
  SpectrumPlan plan(ctx, cfg);
  std::vector<float> out(plan.output_columns() * cfg.count, std::nanf(""));
  plan.run(x, out);
  return out;
}

using Path = SpectrumPlan::Config::FftPath;

TEST_F(SpectrumVulkan, RealFftMatchesEigenForEveryPowerOfTwoLength) {
  for (Path path : {Path::Shared, Path::PerInvocation, Path::Registers})
    for (size_t L = 8; L <= (path == Path::Shared ? 8192u : 1024u); L *= 2) {
      size_t count = std::max<size_t>(3, 16384 / L) + 1;  // odd batch: partial workgroups
      auto x = test::random_floats(count * L, uint32_t(L) + 100);
      SpectrumPlan::Config cfg{count, L, {}};
      cfg.poison = true;
      cfg.fft_path = path;
      SpectrumPlan plan(ctx(), cfg);
      std::vector<float> got(2 * count * (L / 2 + 1), std::nanf(""));
      plan.run_fft_only(x, got);
      std::vector<double> xd(x.begin(), x.end());
      auto ref = rfft_cpu(xd, L);
      std::vector<double> flat(2 * ref.size());
      for (size_t i = 0; i < ref.size(); ++i)
        flat[2 * i] = ref[i].real(), flat[2 * i + 1] = ref[i].imag();
      EXPECT_LT(test::normwise_relative_error(got, flat), 1e-6)
          << "L " << L << " " << plan.fft_path_name();
    }
}

// Auto takes the per-lane paths on CPU devices and the shared-memory Stockham FFT elsewhere
// (DeviceInfo::paths: VKTERRAIN_PATHS=gpu makes lavapipe take the GPU's; ctest runs both).
TEST_F(SpectrumVulkan, AutoPathFollowsTheDevicePaths) {
  const bool cpu = ctx().info().cpu_paths();
  for (size_t L : {256u, 1024u, 4096u}) {
    SpectrumPlan plan(ctx(), SpectrumPlan::Config{3, L, {}});
    std::string want = !cpu || L > 1024 ? "shared" : L <= 512 ? "registers" : "per-invocation";
    EXPECT_EQ(plan.fft_path_name(), want) << "L " << L << ", paths " << ctx().info().paths;
  }
}

TEST_F(SpectrumVulkan, GlobalMemoryFftMatchesToo) {
  for (size_t L : {8u, 16u, 64u, 512u, 2048u}) {
    size_t count = 5;
    auto x = test::random_floats(count * L, uint32_t(L) + 200);
    SpectrumPlan::Config cfg{count, L, {0.01, Detrend::Linear, Window::Hann, Scaling::Density}};
    cfg.fft_path = Path::Global;
    auto got = run_plan(ctx(), cfg, x);
    auto ref = spectrum_cpu(x, L, cfg.options);
    EXPECT_LT(test::normwise_relative_error(got, ref), 1e-5) << "L " << L;
  }
}

// L <= 1024: the fused registers pass (psd_reg) and the separate per-invocation passes
// (detrend_lane, fft_r2c_lane, psd); longer: the device's default (shared-memory FFT).
TEST_F(SpectrumVulkan, PsdMatchesCpuForEveryOption) {
  for (size_t L : {8u, 32u, 512u, 2048u, 8192u}) {
    size_t count = L >= 8192 ? 3 : 21;
    auto x = test::random_floats(count * L, uint32_t(L) + 300, -2.0f, 3.0f);
    std::vector<Path> paths{Path::Auto};
    if (L <= 1024) paths = {Path::Registers, Path::PerInvocation};
    for (Path path : paths)
      for (Detrend d : {Detrend::None, Detrend::Mean, Detrend::Linear}) {
        for (Window w : {Window::None, Window::Hann}) {
          for (Scaling s : {Scaling::Density, Scaling::Magnitude}) {
            // An unrolled L = 512 psd_reg takes lavapipe seconds to build (per window and
            // scaling, cold cache), so at 512 one combination; 8 and 32 take every one.
            bool one = d == Detrend::Linear && w == Window::Hann && s == Scaling::Density;
            if (path == Path::Registers && L == 512 && !one) continue;
            SpectrumOptions o{0.004, d, w, s};
            SpectrumPlan::Config cfg{count, L, o};
            cfg.fft_path = path;
            auto got = run_plan(ctx(), cfg, x);
            auto ref = spectrum_cpu(x, L, o);
            EXPECT_LT(test::normwise_relative_error(got, ref), 1e-5)
                << "L " << L << " detrend " << int(d) << " window " << int(w) << " scaling "
                << int(s) << " path " << int(path);
          }
        }
      }
  }
}

TEST_F(SpectrumVulkan, ParsevalHoldsOnTheDevice) {
  const size_t L = 1024, count = 7;
  auto x = test::random_floats(count * L, 77);
  SpectrumOptions o{0.01, Detrend::Linear, Window::Hann, Scaling::Density};
  auto P = run_plan(ctx(), {count, L, o}, x);
  for (size_t row = 0; row < count; ++row) {
    std::span<const float> xr(x.data() + row * L, L);
    std::vector<double> pr(P.begin() + row * (L / 2 + 1), P.begin() + (row + 1) * (L / 2 + 1));
    EXPECT_NEAR(parseval_ratio(xr, pr, L, 0.01, o.detrend, o.window), 1.0, 1e-5) << "row " << row;
  }
}

TEST_F(SpectrumVulkan, BinnedPsdMatchesCpu) {
  struct Case {
    size_t L;
    double dx;
    const char* grid;
  } cases[] = {
      {1024, 4.0 / 1024, "0:150:0.5"}, {64, 1.3 / 64, "0:35:0.1"}, {16, 0.1, "0.7:5.4:0.1"}};
  // Per-invocation paths bin with psd_bin_lane, the others with psd_bin.
  for (Path path : {Path::Registers, Path::PerInvocation, Path::Shared})
    for (const Case& c : cases) {
      size_t count = 9;
      auto x = test::random_floats(count * c.L, uint32_t(c.L) + 400);
      SpectrumOptions o{c.dx, Detrend::Linear, Window::None, Scaling::Density};
      SpectrumPlan::Config cfg{count, c.L, o};
      cfg.bins = true;
      cfg.grid = BinGrid::parse(c.grid);
      cfg.fft_path = path;
      auto got = run_plan(ctx(), cfg, x);
      auto ref = bin_spectrum_cpu(spectrum_cpu(x, c.L, o), c.L, c.dx, cfg.grid);
      ASSERT_EQ(got.size(), ref.size());
      EXPECT_LT(test::normwise_relative_error(got, ref), 1e-5) << c.grid << " path " << int(path);
    }
}

TEST_F(SpectrumVulkan, PlanIsReusableAcrossRuns) {
  const size_t L = 256, count = 10;
  SpectrumPlan plan(ctx(), {count, L, {}});
  for (uint32_t seed : {1u, 2u}) {
    auto x = test::random_floats(count * L, seed);
    std::vector<float> got(plan.output_columns() * count);
    plan.run(x, got);
    EXPECT_LT(test::normwise_relative_error(got, spectrum_cpu(x, L, {})), 1e-5);
  }
}

TEST_F(SpectrumVulkan, RejectsLengthsTheFftDoesNotTake) {
  for (size_t L : {0u, 4u, 12u, 100u, 16384u}) {
    EXPECT_THROW(SpectrumPlan(ctx(), {2, L, {}}), std::invalid_argument) << L;
  }
  EXPECT_THROW(SpectrumPlan(ctx(), {0, 64, {}}), std::invalid_argument);
  EXPECT_THROW(SpectrumPlan(ctx(), {2, 64, {0.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::spectral
