// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/sensor_features.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "host/fusion/road_models.h"

namespace vkt::fusion {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Linear interpolation of (t, x) at time q (t increasing).
double interp(const std::vector<double>& t, const std::vector<double>& x, double q) {
  if (q <= t.front()) return x.front();
  if (q >= t.back()) return x.back();
  size_t i = size_t(std::upper_bound(t.begin(), t.end(), q) - t.begin());
  double f = (q - t[i - 1]) / (t[i] - t[i - 1]);
  return x[i - 1] + f * (x[i] - x[i - 1]);
}

}  // namespace

std::vector<float> binned_psd(Context* ctx, const std::vector<float>& profiles, size_t length,
                              double dx, const spectral::BinGrid& grid, Profiler* profiler,
                              const char* region) {
  spectral::SpectrumOptions opt;
  opt.dx = dx;
  opt.detrend = spectral::Detrend::Linear;
  if (profiles.empty()) return {};
  std::vector<float> out;
  if (ctx) {
    out = spectral::binned_spectrum_vulkan(*ctx, profiles, length, opt, grid, profiler);
  } else {
    Profiler::CpuScope s(profiler, region);
    auto spec = spectral::spectrum_cpu(profiles, length, opt);
    auto bins = spectral::bin_spectrum_cpu(spec, length, dx, grid);
    out.assign(bins.begin(), bins.end());
  }
  flush_psd_rounding(out, grid.count());
  return out;
}

void band_limit_psd(std::vector<float>& psd, const spectral::BinGrid& grid, double n_hi) {
  const size_t bins = grid.count();
  if (n_hi <= 0 || bins == 0) return;
  for (size_t r = 0; r < psd.size() / bins; ++r)
    for (size_t k = 0; k < bins; ++k)
      if (grid.start + double(k) * grid.step >= n_hi - 1e-9) psd[r * bins + k] = 0.0f;
}

void psd_to_db(std::vector<float>& psd) {
  for (float& v : psd) v = 10.0f * std::log10(std::max(v, 1e-14f));
}

void flush_psd_rounding(std::vector<float>& psd, size_t bins) {
  if (bins == 0) return;
  for (size_t r = 0; r + bins <= psd.size(); r += bins) {
    float top = 0;
    for (size_t b = 0; b < bins; ++b) top = std::max(top, std::fabs(psd[r + b]));
    for (size_t b = 0; b < bins; ++b)
      if (std::fabs(psd[r + b]) < 1e-6f * top) psd[r + b] = 0.0f;
  }
}

std::vector<double> odometry(const DriveLog& log) {
  return displacement_from_speed(log.gps_t, log.gps_speed, log.accel_t);
}

int32_t patch_at(const DriveInput& d, double t, double footprint_m) {
  double j = std::floor((interp(d.log.accel_t, d.x, t) + footprint_m) / kPatchLength);
  return j >= 0 && j < double(d.patches) ? int32_t(j) : -1;
}

SensorFeatures patch_mean_rows(const std::vector<float>& rows, size_t bins,
                               const std::vector<int32_t>& row_patch, size_t patches) {
  std::vector<double> sum(patches * bins, 0.0);
  std::vector<uint32_t> count(patches, 0);
  for (size_t r = 0; r < row_patch.size(); ++r) {
    int32_t j = row_patch[r];
    if (j < 0) continue;
    ++count[j];
    for (size_t b = 0; b < bins; ++b) sum[size_t(j) * bins + b] += rows[r * bins + b];
  }
  SensorFeatures out;
  out.dims = uint32_t(bins);
  for (size_t j = 0; j < patches; ++j) {
    if (count[j] == 0) continue;
    out.patch.push_back(int32_t(j));
    for (size_t b = 0; b < bins; ++b) out.x.push_back(float(sum[j * bins + b] / count[j]));
  }
  return out;
}

PsdPlans::PsdPlans(Context* ctx, size_t length, double dx, const spectral::BinGrid& grid)
    : ctx_(ctx), length_(length), dx_(dx), grid_(grid) {}

PsdPlans::~PsdPlans() = default;

std::vector<float> PsdPlans::run(const std::vector<float>& profiles, size_t rows) {
  if (rows == 0) return {};
  if (!ctx_) return binned_psd(nullptr, profiles, length_, dx_, grid_, nullptr, "psd");
  auto& plan = plans_[rows];
  if (!plan) {
    spectral::SpectrumPlan::Config c;
    c.count = rows;
    c.length = length_;
    c.options.dx = dx_;
    c.options.detrend = spectral::Detrend::Linear;
    c.bins = true;
    c.grid = grid_;
    plan = std::make_unique<spectral::SpectrumPlan>(*ctx_, c);
  }
  std::vector<float> out(rows * grid_.count());
  plan->run(profiles, out);
  flush_psd_rounding(out, grid_.count());
  return out;
}

DriveFeatures extract_features(const DriveLog& log, const FeatureConfig& c, Context* ctx,
                               Profiler* profiler) {
  if (log.accel.size() < 16 || log.gps_t.size() < 2)
    throw std::runtime_error("drive: too short to classify");
  DriveFeatures f;
  std::vector<double> x = odometry(log);
  f.patches = size_t(std::max(0.0, std::floor(x.back() / kPatchLength)));
  if (f.patches < 8)
    throw std::runtime_error("drive: only " + std::to_string(f.patches) +
                             " patches of 4 m driven (need 8)");
  f.truth.assign(f.patches, -1);
  for (size_t j = 0; j < f.patches; ++j) {
    double mid = (double(j) + 0.5) * kPatchLength;
    size_t k = size_t(std::lower_bound(x.begin(), x.end(), mid) - x.begin());
    double t = log.accel_t[std::min(k, x.size() - 1)];
    size_t i =
        size_t(std::lower_bound(log.truth_t.begin(), log.truth_t.end(), t) - log.truth_t.begin());
    if (i < log.truth_terrain.size()) f.truth[j] = log.truth_terrain[i];
  }
  const DriveInput drive{log, x, f.patches, c, ctx, profiler};
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    f.sensor[s] = kSensors[s].features->drive(drive);
    f.feature_ms[s] = ms_since(t0);
  }
  return f;
}

}  // namespace vkt::fusion
