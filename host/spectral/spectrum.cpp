// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives, per path (spectrum.h):
//   shared memory  spectrum_detrend, spectrum_fft_r2c (or spectrum_fft_stage + spectrum_fft_post
//                  when L/2 complex values exceed shared memory), spectrum_psd, spectrum_psd_bin
//   per invocation spectrum_detrend_lane, spectrum_fft_r2c_lane, spectrum_psd,
//                  spectrum_psd_bin_lane
//   registers      spectrum_psd_reg (all in one), spectrum_fft_r2c_reg (run_fft_only)
#include "host/spectral/spectrum.h"

#include <algorithm>
#include <cstdlib>
#include <bit>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace vkt::spectral {

// ---- names and grids ---------------------------------------------------------------------

Detrend parse_detrend(const std::string& name) {
  if (name == "linear") return Detrend::Linear;
  if (name == "mean" || name == "constant") return Detrend::Mean;
  if (name == "none") return Detrend::None;
  throw std::invalid_argument("unknown detrend '" + name + "' (linear, mean or none)");
}
Window parse_window(const std::string& name) {
  if (name == "hann") return Window::Hann;
  if (name == "none" || name == "boxcar") return Window::None;
  throw std::invalid_argument("unknown window '" + name + "' (hann or none)");
}
Scaling parse_scaling(const std::string& name) {
  if (name == "density") return Scaling::Density;
  if (name == "magnitude") return Scaling::Magnitude;
  throw std::invalid_argument("unknown scaling '" + name + "' (density or magnitude)");
}

// Whole bands only; the 1e-9 absorbs decimal steps such as 0.1 (35 / 0.1 = 349.99999...).
size_t BinGrid::count() const { return size_t(std::floor((stop - start) / step + 1e-9)); }

BinGrid BinGrid::parse(const std::string& text) {
  BinGrid g;
  size_t a = text.find(':'), b = a == std::string::npos ? a : text.find(':', a + 1);
  auto bad = [&](const std::string& why) {
    return std::invalid_argument("bad frequency grid '" + text + "': " + why);
  };
  if (b == std::string::npos) throw bad("expected start:stop:step");
  try {
    size_t used = 0;
    std::string parts[3] = {text.substr(0, a), text.substr(a + 1, b - a - 1), text.substr(b + 1)};
    double* dst[3] = {&g.start, &g.stop, &g.step};
    for (int i = 0; i < 3; ++i) {
      *dst[i] = std::stod(parts[i], &used);
      if (used != parts[i].size()) throw bad("'" + parts[i] + "' is not a number");
    }
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).rfind("bad frequency grid", 0) == 0) throw;
    throw bad("expected three numbers start:stop:step");
  } catch (const std::out_of_range&) {
    throw bad("number out of range");
  }
  if (!std::isfinite(g.start) || !std::isfinite(g.stop) || !std::isfinite(g.step))
    throw bad("not finite");
  if (g.start < 0) throw bad("start must be >= 0");
  if (g.step <= 0) throw bad("step must be > 0");
  if (g.stop <= g.start) throw bad("stop must exceed start");
  if (g.count() < 1) throw bad("no band: step larger than stop - start");
  if (g.count() > 1000000) throw bad("more than a million bands");
  return g;
}

size_t spectrum_bins(size_t length) { return length / 2 + 1; }

std::vector<BandRule> band_rules(const BinGrid& grid, size_t length, double dx) {
  const size_t bins = spectrum_bins(length);
  const double df = 1.0 / (double(length) * dx);
  const double eps = 1e-9;  // a bin exactly on a band edge belongs to the band above it
  std::vector<BandRule> rules(grid.count());
  for (size_t b = 0; b < rules.size(); ++b) {
    double lo = grid.start + double(b) * grid.step, hi = lo + grid.step;
    double first = std::max(0.0, std::ceil(lo / df - eps));
    double last = std::min(double(bins), std::ceil(hi / df - eps));  // exclusive
    BandRule r{0, 0, kNoBin, 0.0f};
    if (last > first) {
      r.first = uint32_t(first);
      r.count = uint32_t(last - first);
    } else {
      double centre = 0.5 * (lo + hi) / df;  // in bins
      if (centre <= double(bins - 1)) {
        double k0 = std::min(std::floor(centre), double(bins - 2));
        r.lo = uint32_t(k0);
        r.weight = float(centre - k0);
      }
    }
    rules[b] = r;
  }
  return rules;
}

std::vector<double> window_weights(Window window, size_t length) {
  std::vector<double> w(length, 1.0);
  if (window == Window::Hann) {
    for (size_t n = 0; n < length; ++n) {
      w[n] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * double(n) / double(length));
    }
  }
  return w;
}

namespace {

void check_shape(std::span<const float> profiles, size_t length, const char* who) {
  if (length < 2)
    throw std::invalid_argument(std::string(who) + ": profiles need at least 2 samples");
  if (profiles.size() % length != 0) {
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(profiles.size()) +
                                " values are not a whole number of profiles of " +
                                std::to_string(length));
  }
}

double sum_of_squares(const std::vector<double>& w) {
  double s = 0;
  for (double v : w) s += v * v;
  return s;
}

}  // namespace

// ---- CPU reference -----------------------------------------------------------------------

std::vector<double> detrend_window_cpu(std::span<const float> profiles, size_t length,
                                       Detrend detrend, Window window) {
  check_shape(profiles, length, "detrend");
  const std::vector<double> w = window_weights(window, length);
  const double L = double(length), centre = 0.5 * (L - 1.0);
  const double tt = L * (L * L - 1.0) / 12.0;  // sum of (n - centre)^2
  std::vector<double> out(profiles.size());
  for (size_t row = 0; row < profiles.size() / length; ++row) {
    const float* x = profiles.data() + row * length;
    double s0 = 0, s1 = 0;
    for (size_t n = 0; n < length; ++n) {
      s0 += x[n];
      s1 += (double(n) - centre) * x[n];
    }
    double mean = detrend == Detrend::None ? 0.0 : s0 / L;
    double slope = detrend == Detrend::Linear ? s1 / tt : 0.0;
    for (size_t n = 0; n < length; ++n) {
      out[row * length + n] = (double(x[n]) - mean - slope * (double(n) - centre)) * w[n];
    }
  }
  return out;
}

std::vector<std::complex<double>> rfft_cpu(std::span<const double> rows, size_t length) {
  const size_t bins = spectrum_bins(length), count = rows.size() / length;
  Eigen::FFT<double> fft;
  std::vector<double> in(length);
  std::vector<std::complex<double>> full, out(count * bins);
  for (size_t row = 0; row < count; ++row) {
    std::copy_n(rows.data() + row * length, length, in.begin());
    fft.fwd(full, in);
    std::copy_n(full.begin(), bins, out.begin() + row * bins);
  }
  return out;
}

std::vector<double> spectrum_cpu(std::span<const float> profiles, size_t length,
                                 const SpectrumOptions& o) {
  check_shape(profiles, length, "spectrum");
  auto y = detrend_window_cpu(profiles, length, o.detrend, o.window);
  auto X = rfft_cpu(y, length);
  const size_t bins = spectrum_bins(length);
  const double scale = o.dx / sum_of_squares(window_weights(o.window, length));
  const bool has_nyquist = length % 2 == 0;
  std::vector<double> out(X.size());
  for (size_t i = 0; i < X.size(); ++i) {
    size_t k = i % bins;
    if (o.scaling == Scaling::Magnitude) {
      out[i] = std::abs(X[i]);
    } else {
      double c = (k == 0 || (has_nyquist && k == bins - 1)) ? 1.0 : 2.0;
      out[i] = c * scale * std::norm(X[i]);
    }
  }
  return out;
}

std::vector<double> bin_spectrum_cpu(std::span<const double> spectrum, size_t length, double dx,
                                     const BinGrid& grid) {
  const size_t bins = spectrum_bins(length);
  if (spectrum.size() % bins != 0) throw std::invalid_argument("bin_spectrum: ragged spectrum");
  const auto rules = band_rules(grid, length, dx);
  const size_t count = spectrum.size() / bins;
  std::vector<double> out(count * rules.size());
  for (size_t row = 0; row < count; ++row) {
    const double* s = spectrum.data() + row * bins;
    for (size_t b = 0; b < rules.size(); ++b) {
      const BandRule& r = rules[b];
      double v = 0;
      if (r.count > 0) {
        for (uint32_t k = 0; k < r.count; ++k) v += s[r.first + k];
        v /= double(r.count);
      } else if (r.lo != kNoBin) {
        v = (1.0 - double(r.weight)) * s[r.lo] + double(r.weight) * s[r.lo + 1];
      }
      out[row * rules.size() + b] = v;
    }
  }
  return out;
}

// ---- Vulkan ------------------------------------------------------------------------------

bool vulkan_length_supported(size_t length) {
  return length >= 8 && length <= 8192 && std::has_single_bit(length);
}

namespace {

struct DetrendPush {
  uint32_t length, count, first, mode, window;
};
static_assert(sizeof(DetrendPush) == 20);
struct FftPush {
  uint32_t count, first;
};
static_assert(sizeof(FftPush) == 8);
struct StagePush {
  uint32_t count, first, m, p, radix;
};
static_assert(sizeof(StagePush) == 20);
struct PostPush {
  uint32_t count, first, m;
};
static_assert(sizeof(PostPush) == 12);
struct PsdRegPush {
  uint32_t count, first;
  float scale, mean_on, slope_on;
};
static_assert(sizeof(PsdRegPush) == 20);
struct PsdPush {
  uint32_t bins, count, first, magnitude;
  float scale;
};
static_assert(sizeof(PsdPush) == 20);
struct BinPush {
  uint32_t bins, bands, count, first;
};
static_assert(sizeof(BinPush) == 16);
struct BinLanePush {
  uint32_t bins, bands, count, first, active;
};
static_assert(sizeof(BinLanePush) == 20);
static_assert(sizeof(BandRule) == 16);

uint32_t log2_of(size_t v) { return uint32_t(std::countr_zero(v)); }

constexpr size_t kMaxRegistersLength = 512;  // fft_r2c_reg / psd_reg: L <= 512

}  // namespace

struct SpectrumPlan::Impl {
  Context& ctx;
  Config cfg;
  size_t m = 0, bins = 0;
  uint32_t per_group = 1;  // profiles per workgroup of fft_r2c
  uint32_t chunk = 1;      // profiles per dispatch (workgroup-count limits)
  bool shared_fft = false;
  bool lane_fft = false;  // one invocation per profile (CPU devices)
  bool reg_fft = false;   // ... held in registers (fft_r2c_reg)
  bool lane_detrend = false;

  Buffer<float> input, detrended, twiddle, spectrum, power;
  std::optional<Buffer<float>> scratch_a, scratch_b;  // global-memory FFT only
  std::optional<Buffer<BandRule>> rules;
  uint32_t active_bands = 0;  // bands after these are above Nyquist (all 0)
  std::optional<Buffer<float>> binned;
  std::unique_ptr<Kernel> k_detrend, k_fft, k_stage, k_post, k_psd, k_bin;
  std::unique_ptr<Kernel> k_psd_reg;  // registers path: detrend + window + FFT + PSD in one pass
  CommandList list;
  bool recorded_fft_only = false, recorded = false;

  Impl(Context& c, const Config& config)
      : ctx(c),
        cfg(config),
        m(config.length / 2),
        bins(spectrum_bins(config.length)),
        input(c, config.count * config.length),
        detrended(c, config.count * config.length),
        twiddle(c, 2 * config.length),
        spectrum(c, 2 * config.count * spectrum_bins(config.length)),
        power(c, config.count * spectrum_bins(config.length)),
        list(c) {
    plan_fft();
    upload_twiddles();
    if (!reg_fft) {  // the registers path builds its kernels when first recorded (psd_reg,
                     // fft_r2c_reg)
      k_detrend = lane_detrend
                      ? std::make_unique<Kernel>(ctx, "spectrum_detrend_lane",
                                                 std::array<uint32_t, 3>{lane_group(), 1, 1})
                      : std::make_unique<Kernel>(ctx, "spectrum_detrend",
                                                 std::array<uint32_t, 3>{detrend_threads(), 1, 1});
      k_psd = std::make_unique<Kernel>(ctx, "spectrum_psd", std::array<uint32_t, 3>{64, 1, 1});
    }
    if (cfg.bins) {
      auto r = band_rules(cfg.grid, cfg.length, cfg.options.dx);
      rules.emplace(ctx, std::span<const BandRule>(r));
      active_bands = uint32_t(r.size());
      while (active_bands > 0 && r[active_bands - 1].count == 0 && r[active_bands - 1].lo == kNoBin)
        --active_bands;
      binned.emplace(ctx, cfg.count * r.size());
      k_bin = lane_fft ? std::make_unique<Kernel>(ctx, "spectrum_psd_bin_lane",
                                                  std::array<uint32_t, 3>{lane_group(), 1, 1})
                       : std::make_unique<Kernel>(ctx, "spectrum_psd_bin",
                                                  std::array<uint32_t, 3>{64, 1, 1});
    }
  }

  // Workgroups of 64 for a grid-stride pass over `total` values: at most 1024 (CPU drivers pay
  // per workgroup; 65536 invocations keep a GPU busy on these memory-bound passes).
  static uint32_t stride_groups(size_t total) {
    return uint32_t(std::clamp<size_t>((total + 63) / 64, 1, 1024));
  }

  // Invocations per group of the per-invocation kernels: one SIMD vector on lavapipe (8, 16 and
  // 128 measured the same within the noise of the shared 2-core machine).
  static uint32_t lane_group() { return 8u; }

  uint32_t detrend_threads() const {
    uint32_t t = 32;
    while (t < 256 && t * 4 < cfg.length) t *= 2;  // about 4 samples per invocation
    return t;
  }

  void plan_fft() {
    const auto& lim = ctx.limits();
    using Path = Config::FftPath;
    const bool cpu_device = ctx.info().cpu_paths();
    const size_t threads = m / 4;
    const bool shared_fits = m * sizeof(float) * 2 <= lim.maxComputeSharedMemorySize &&
                             threads <= lim.maxComputeWorkGroupInvocations &&
                             threads <= lim.maxComputeWorkGroupSize[0];
    Path path = cfg.fft_path;
    // Registers up to L = 512: unrolled, L = 1024 takes lavapipe ~10x longer to compile than
    // 512 (tens of seconds), so 1024 keeps the private-array kernel.
    if (path == Path::Auto)
      path = cpu_device && cfg.length <= 1024 ? Path::Registers : Path::Shared;
    if (path == Path::Registers && cfg.length > kMaxRegistersLength) path = Path::PerInvocation;
    if (path == Path::PerInvocation && cfg.length > 1024) path = Path::Shared;
    if (path == Path::Shared && !shared_fits) path = Path::Global;
    reg_fft = path == Path::Registers;
    lane_fft = path == Path::PerInvocation || reg_fft;
    lane_detrend = cpu_device || lane_fft;
    if (lane_fft && !reg_fft) {
      k_fft = std::make_unique<Kernel>(ctx, "spectrum_fft_r2c_lane",
                                       std::array<uint32_t, 3>{lane_group(), 1, 1},
                                       std::vector<uint32_t>{log2_of(m)});
    }
    shared_fft = path == Path::Shared;
    if (shared_fft) {
      // Enough profiles per group for ~64 invocations, within shared memory and group limits.
      while (threads * per_group < 64 &&
             (per_group * 2) * m * 8 <= lim.maxComputeSharedMemorySize &&
             per_group * 2 <= lim.maxComputeWorkGroupSize[1] &&
             threads * per_group * 2 <= lim.maxComputeWorkGroupInvocations) {
        per_group *= 2;
      }
      k_fft = std::make_unique<Kernel>(ctx, "spectrum_fft_r2c",
                                       std::array<uint32_t, 3>{uint32_t(threads), per_group, 1},
                                       std::vector<uint32_t>{log2_of(m), uint32_t(per_group * m)});
    } else if (path == Path::Global) {
      scratch_a.emplace(ctx, 2 * cfg.count * m);
      scratch_b.emplace(ctx, 2 * cfg.count * m);
      k_stage =
          std::make_unique<Kernel>(ctx, "spectrum_fft_stage", std::array<uint32_t, 3>{64, 1, 1});
      k_post =
          std::make_unique<Kernel>(ctx, "spectrum_fft_post", std::array<uint32_t, 3>{64, 1, 1});
    }
    // Profiles per dispatch: 2D dispatches put profiles on y, shared FFT groups on x.
    size_t max_profiles =
        std::min<size_t>(lim.maxComputeWorkGroupCount[0], lim.maxComputeWorkGroupCount[1]);
    if (shared_fft)
      max_profiles =
          std::min<size_t>(max_profiles, size_t(lim.maxComputeWorkGroupCount[0]) * per_group);
    chunk = uint32_t(std::max<size_t>(1, std::min(max_profiles, cfg.count)));
  }

  void upload_twiddles() {
    std::vector<float> tw(2 * cfg.length);
    for (size_t j = 0; j < cfg.length; ++j) {
      double a = -2.0 * std::numbers::pi * double(j) / double(cfg.length);
      tw[2 * j] = float(std::cos(a));
      tw[2 * j + 1] = float(std::sin(a));
    }
    twiddle.upload(tw);
  }

  // Records the real FFT of `src` (count x L floats) into `spectrum` (count x (M+1) complex).
  void record_fft(const Buffer<float>& src) {
    if (reg_fft && !k_fft) {
      k_fft = std::make_unique<Kernel>(ctx, "spectrum_fft_r2c_reg",
                                       std::array<uint32_t, 3>{lane_group(), 1, 1},
                                       std::vector<uint32_t>{log2_of(m)});
    }
    list.begin_region("fft");
    for (uint32_t first = 0; first < cfg.count; first += chunk) {
      uint32_t count = uint32_t(cfg.count);
      if (lane_fft) {
        uint32_t n = std::min<uint32_t>(chunk, count - first);
        list.dispatch(*k_fft, {&src, &spectrum, &twiddle}, FftPush{count, first}, {n, 1, 1});
        continue;
      }
      if (shared_fft) {
        uint32_t n = std::min<uint32_t>(chunk, count - first);
        list.dispatch_groups(*k_fft, {&src, &spectrum, &twiddle}, FftPush{count, first},
                             {(n + per_group - 1) / per_group, 1, 1});
        continue;
      }
      uint32_t n = std::min<uint32_t>(chunk, count - first);
      const BufferBase* in = &src;
      Buffer<float>* out = &*scratch_a;
      uint32_t p = 1;
      auto stage = [&](uint32_t radix) {
        list.dispatch(*k_stage, {in, out, &twiddle}, StagePush{count, first, uint32_t(m), p, radix},
                      {uint32_t(m / radix), n, 1});
        in = out;
        out = out == &*scratch_a ? &*scratch_b : &*scratch_a;
        p *= radix;
      };
      if (log2_of(m) % 2 == 1) stage(2);
      while (p < m) stage(4);
      list.dispatch(*k_post, {in, &spectrum, &twiddle}, PostPush{count, first, uint32_t(m)},
                    {uint32_t(m + 1), n, 1});
    }
    list.end_region();
  }

  void poison_all() {
    for (BufferBase* b : std::initializer_list<BufferBase*>{&detrended, &spectrum, &power})
      b->fill_bytes(0xff);
    if (scratch_a) scratch_a->fill_bytes(0xff), scratch_b->fill_bytes(0xff);
    if (binned) binned->fill_bytes(0xff);
  }

  void record_full() {
    const uint32_t count = uint32_t(cfg.count);
    double sw2 = 0;
    for (double w : window_weights(cfg.options.window, cfg.length)) sw2 += w * w;
    list.begin();
    if (reg_fft) {  // one fused pass
      if (!k_psd_reg) {
        k_psd_reg = std::make_unique<Kernel>(
            ctx, "spectrum_psd_reg", std::array<uint32_t, 3>{lane_group(), 1, 1},
            std::vector<uint32_t>{log2_of(m), uint32_t(cfg.options.window),
                                  uint32_t(cfg.options.scaling == Scaling::Magnitude)});
      }
      list.begin_region("psd_reg");
      for (uint32_t first = 0; first < count; first += chunk) {
        uint32_t n = std::min<uint32_t>(chunk, count - first);
        float mean_on = cfg.options.detrend == Detrend::None ? 0.0f : 1.0f;
        float slope_on = cfg.options.detrend == Detrend::Linear ? 1.0f : 0.0f;
        list.dispatch(*k_psd_reg, {&input, &power},
                      PsdRegPush{count, first, float(cfg.options.dx / sw2), mean_on, slope_on},
                      {n, 1, 1});
      }
      list.end_region();
      record_bins();
      list.end();
      recorded = true;
      recorded_fft_only = false;
      return;
    }
    list.begin_region("detrend");
    for (uint32_t first = 0; first < count; first += chunk) {
      uint32_t n = std::min<uint32_t>(chunk, count - first);
      DetrendPush push{uint32_t(cfg.length), count, first, uint32_t(cfg.options.detrend),
                       uint32_t(cfg.options.window)};
      if (lane_detrend) {
        list.dispatch(*k_detrend, {&input, &detrended, &twiddle}, push, {n, 1, 1});
      } else {
        list.dispatch_groups(*k_detrend, {&input, &detrended, &twiddle}, push, {n, 1, 1});
      }
    }
    list.end_region();
    record_fft(detrended);
    list.begin_region("psd");
    list.dispatch_groups(
        *k_psd, {&spectrum, &power},
        PsdPush{uint32_t(bins), count, 0, uint32_t(cfg.options.scaling == Scaling::Magnitude),
                float(cfg.options.dx / sw2)},
        {stride_groups(cfg.count * bins), 1, 1});
    list.end_region();
    record_bins();
    list.end();
    recorded = true;
    recorded_fft_only = false;
  }

  void record_bins() {
    if (!cfg.bins) return;
    list.begin_region("psd_bin");
    uint32_t bands = uint32_t(rules->size()), count = uint32_t(cfg.count);
    if (lane_fft) {  // psd_bin_lane: one invocation per profile
      for (uint32_t first = 0; first < count; first += chunk) {
        list.dispatch(*k_bin, {&power, &*rules, &*binned},
                      BinLanePush{uint32_t(bins), bands, count, first, active_bands},
                      {std::min<uint32_t>(chunk, count - first), 1, 1});
      }
    } else {
      list.dispatch_groups(*k_bin, {&power, &*rules, &*binned},
                           BinPush{uint32_t(bins), bands, count, 0},
                           {stride_groups(cfg.count * bands), 1, 1});
    }
    list.end_region();
  }

  void record_fft_only() {
    list.begin();
    record_fft(input);
    list.end();
    recorded = true;
    recorded_fft_only = true;
  }
};

SpectrumPlan::SpectrumPlan(Context& ctx, const Config& config) {
  if (!vulkan_length_supported(config.length)) {
    throw std::invalid_argument("spectrum: length " + std::to_string(config.length) +
                                " is not a power of two in [8, 8192] (the Vulkan FFT's lengths; "
                                "use the CPU backend or resample)");
  }
  if (config.count == 0) throw std::invalid_argument("spectrum: no profiles");
  if (config.count > 0xffffffffull / config.length)
    throw std::invalid_argument("spectrum: too many profiles");
  if (!(config.options.dx > 0) || !std::isfinite(config.options.dx)) {
    throw std::invalid_argument("spectrum: dx must be a positive number");
  }
  impl_ = std::make_unique<Impl>(ctx, config);
}

SpectrumPlan::~SpectrumPlan() = default;

size_t SpectrumPlan::output_columns() const {
  return impl_->cfg.bins ? impl_->cfg.grid.count() : impl_->bins;
}
const char* SpectrumPlan::fft_path_name() const {
  if (impl_->reg_fft) return "registers";
  return impl_->lane_fft ? "per-invocation" : impl_->shared_fft ? "shared" : "global";
}

void SpectrumPlan::run(std::span<const float> profiles, std::span<float> out, Profiler* profiler) {
  Impl& p = *impl_;
  if (profiles.size() != p.cfg.count * p.cfg.length ||
      out.size() != p.cfg.count * output_columns()) {
    throw std::invalid_argument("spectrum plan: input or output size differs from the plan");
  }
  p.input.upload(profiles);
  if (p.cfg.poison) p.poison_all();
  if (!p.recorded || p.recorded_fft_only) p.record_full();
  p.list.run(profiler);
  (p.cfg.bins ? *p.binned : p.power).download(out);
}

void SpectrumPlan::run_fft_only(std::span<const float> profiles, std::span<float> out_complex,
                                Profiler* profiler) {
  Impl& p = *impl_;
  if (profiles.size() != p.cfg.count * p.cfg.length ||
      out_complex.size() != 2 * p.cfg.count * p.bins) {
    throw std::invalid_argument("spectrum plan: input or output size differs from the plan");
  }
  p.input.upload(profiles);
  if (p.cfg.poison) p.poison_all();
  if (!p.recorded || !p.recorded_fft_only) p.record_fft_only();
  p.list.run(profiler);
  p.spectrum.download(out_complex);
}

void SpectrumPlan::resubmit(bool fft_only) {
  Impl& p = *impl_;
  if (!p.recorded || p.recorded_fft_only != fft_only) {
    if (fft_only) {
      p.record_fft_only();
    } else {
      p.record_full();
    }
  }
  p.list.run(nullptr);
}

std::vector<float> spectrum_vulkan(Context& ctx, std::span<const float> profiles, size_t length,
                                   const SpectrumOptions& options, Profiler* profiler) {
  check_shape(profiles, length, "spectrum");
  SpectrumPlan plan(ctx, {profiles.size() / length, length, options});
  std::vector<float> out(plan.output_columns() * (profiles.size() / length));
  plan.run(profiles, out, profiler);
  return out;
}

std::vector<float> binned_spectrum_vulkan(Context& ctx, std::span<const float> profiles,
                                          size_t length, const SpectrumOptions& options,
                                          const BinGrid& grid, Profiler* profiler) {
  check_shape(profiles, length, "spectrum");
  SpectrumPlan::Config cfg{profiles.size() / length, length, options};
  cfg.bins = true;
  cfg.grid = grid;
  SpectrumPlan plan(ctx, cfg);
  std::vector<float> out(plan.output_columns() * cfg.count);
  plan.run(profiles, out, profiler);
  return out;
}

}  // namespace vkt::spectral
