#include "host/fusion/sensor_features.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "host/fusion/road_models.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"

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

int32_t patch_of(double x, size_t patches) {
  double j = std::floor(x / kPatchLength);
  return j >= 0 && j < double(patches) ? int32_t(j) : -1;
}

SensorFeatures accelerometer_features(const DriveLog& log, const std::vector<double>& x,
                                      size_t patches, const FeatureConfig& c, Context* ctx,
                                      Profiler* profiler) {
  std::vector<double> a(log.accel.begin(), log.accel.end());
  std::vector<double> y;
  {
    Profiler::CpuScope s(profiler, "quarter_car_inverse");
    y = quarter_car_inverse(QuarterCar{}, a, log.accel_hz);
    if (c.accel_f_hi_hz > 0) lowpass_zero_phase(y, log.accel_hz, c.accel_f_hi_hz);
  }
  // Uniform resampling in x: x is non-decreasing (flat while stopped); interpolate between the
  // last sample at or before and the first after.
  size_t L = c.profile_samples;
  double dx = kPatchLength / double(L);
  std::vector<float> profiles(patches * L);
  size_t k = 0;
  for (size_t j = 0; j < patches; ++j)
    for (size_t m = 0; m < L; ++m) {
      double q = double(j) * kPatchLength + double(m) * dx;
      while (k + 1 < x.size() && x[k + 1] <= q) ++k;
      size_t k1 = std::min(x.size() - 1, k + 1);
      double span = x[k1] - x[k], f = span > 0 ? std::clamp((q - x[k]) / span, 0.0, 1.0) : 0.0;
      profiles[j * L + m] = float(y[k] + f * (y[k1] - y[k]));
    }
  SensorFeatures out;
  out.x = binned_psd(ctx, profiles, L, dx, c.accel_grid, profiler, "accel_psd");
  band_limit_psd(out.x, c.accel_grid, c.accel_n_hi);
  if (c.psd_db) psd_to_db(out.x);
  out.dims = uint32_t(c.accel_grid.count());
  for (size_t j = 0; j < patches; ++j) out.patch.push_back(int32_t(j));
  return out;
}

SensorFeatures camera_features(const DriveLog& log, const std::vector<double>& x, size_t patches,
                               const FeatureConfig& c, Context* ctx, Profiler* profiler) {
  size_t frames = log.camera_t.size();
  int H = log.camera_height, W = log.camera_width;
  texture::LevelBatch batch = texture::quantize_u8(log.camera, frames, H, W, c.glcm_levels);
  texture::GlcmOptions opt = camera_glcm_options();
  const size_t angles = 4;
  texture::Conventions conv = texture::paper_conventions();
  std::vector<float> all;  // [frame * angle][kFeatureCount]
  if (ctx) {
    all = texture::glcm_features_vulkan(*ctx, batch, opt, conv, profiler);
  } else {
    Profiler::CpuScope s(profiler, "glcm");
    auto m = texture::glcm_cpu(batch, opt);
    auto f = texture::features_cpu(m, c.glcm_levels, conv);
    all.assign(f.begin(), f.end());
  }
  std::vector<int> which = texture::parse_features("all");
  std::vector<float> sel = texture::select_features<float>(all, which);  // [frame * angle][20]
  SensorFeatures out;
  out.dims = uint32_t(which.size() * angles);
  out.x = std::move(sel);  // frame-major, then angle, then feature: already frames x 80
  for (size_t f = 0; f < frames; ++f)
    out.patch.push_back(
        patch_of(interp(log.accel_t, x, log.camera_t[f]) + log.camera_footprint_m, patches));
  return out;
}

SensorFeatures lrf_features(const std::vector<float>& ranges, const std::vector<double>& t,
                            const LrfGeometry& g, const DriveLog& log, const std::vector<double>& x,
                            size_t patches, const FeatureConfig& c, Context* ctx,
                            Profiler* profiler, const char* region) {
  std::vector<size_t> kept;
  std::vector<float> profiles = lateral_profiles(ranges, g, c.lateral_samples, kept);
  double dx = g.roi_m / double(c.lateral_samples);
  std::vector<float> psd =
      binned_psd(ctx, profiles, c.lateral_samples, dx, c.lrf_grid, profiler, region);
  size_t bins = c.lrf_grid.count();
  // Mean PSD per patch.
  std::vector<double> sum(patches * bins, 0.0);
  std::vector<uint32_t> count(patches, 0);
  for (size_t r = 0; r < kept.size(); ++r) {
    int32_t j = patch_of(interp(log.accel_t, x, t[kept[r]]) + g.footprint_m, patches);
    if (j < 0) continue;
    ++count[j];
    for (size_t b = 0; b < bins; ++b) sum[size_t(j) * bins + b] += psd[r * bins + b];
  }
  SensorFeatures out;
  out.dims = uint32_t(bins);
  for (size_t j = 0; j < patches; ++j) {
    if (count[j] == 0) continue;
    out.patch.push_back(int32_t(j));
    for (size_t b = 0; b < bins; ++b) out.x.push_back(float(sum[j * bins + b] / count[j]));
  }
  if (c.psd_db) psd_to_db(out.x);
  return out;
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

texture::GlcmOptions camera_glcm_options() {
  texture::GlcmOptions o;
  std::vector<int> d{1};
  std::vector<double> angles{0, 45, 90, 135};
  o.offsets = texture::offsets_from(d, angles);
  o.symmetric = true;
  o.average = false;
  return o;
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

const char* sensor_key(int sensor) {
  static const char* keys[] = {"accelerometer", "camera", "lrf1", "lrf2"};
  return sensor >= 0 && sensor < kSensorCount ? keys[sensor] : "unknown";
}

std::vector<double> odometry(const DriveLog& log) {
  return displacement_from_speed(log.gps_t, log.gps_speed, log.accel_t);
}

std::vector<float> lateral_profiles(const std::vector<float>& ranges, const LrfGeometry& g,
                                    size_t samples, std::vector<size_t>& kept) {
  size_t beams = size_t(g.beams), scans = ranges.size() / beams;
  double half = 0.5 * g.roi_m, alpha = g.tilt_deg * std::numbers::pi / 180.0;
  bool downward = std::fabs(g.tilt_deg - 90.0) < 1e-9;
  std::vector<float> out;
  std::vector<double> l, z;
  kept.clear();
  for (size_t s = 0; s < scans; ++s) {
    l.clear();
    z.clear();
    for (size_t j = 0; j < beams; ++j) {
      double r = ranges[s * beams + j];
      if (!(r > 0)) continue;  // no return
      double th = (g.first_deg + g.step_deg * double(j)) * std::numbers::pi / 180.0;
      double lat = r * std::sin(th);
      double vert = downward ? r * std::cos(th) : r * std::cos(th) * std::sin(alpha);
      if (std::fabs(lat) > half || std::cos(th) <= 0) continue;
      l.push_back(lat);
      z.push_back(g.height_m - vert);
    }
    if (l.size() < 8) continue;
    // Beams sweep monotonically in l; sort anyway (noise cannot reorder them, bad data might).
    std::vector<size_t> order(l.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return l[a] < l[b]; });
    kept.push_back(s);
    size_t k = 0;
    for (size_t m = 0; m < samples; ++m) {
      double q = -half + (double(m) + 0.5) * g.roi_m / double(samples);
      while (k + 2 < order.size() && l[order[k + 1]] <= q) ++k;
      double l0 = l[order[k]], l1 = l[order[k + 1]];
      double f = l1 > l0 ? std::clamp((q - l0) / (l1 - l0), 0.0, 1.0) : 0.0;
      out.push_back(float(z[order[k]] + f * (z[order[k + 1]] - z[order[k]])));
    }
  }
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
  auto t0 = Clock::now();
  f.sensor[kAccelerometer] = accelerometer_features(log, x, f.patches, c, ctx, profiler);
  f.feature_ms[kAccelerometer] = ms_since(t0);
  t0 = Clock::now();
  f.sensor[kCamera] = camera_features(log, x, f.patches, c, ctx, profiler);
  f.feature_ms[kCamera] = ms_since(t0);
  t0 = Clock::now();
  f.sensor[kLrfForward] = lrf_features(log.lrf_fwd, log.lrf_fwd_t, log.fwd_geo, log, x, f.patches,
                                       c, ctx, profiler, "lrf1_psd");
  f.feature_ms[kLrfForward] = ms_since(t0);
  t0 = Clock::now();
  f.sensor[kLrfDown] = lrf_features(log.lrf_down, log.lrf_down_t, log.down_geo, log, x, f.patches,
                                    c, ctx, profiler, "lrf2_psd");
  f.feature_ms[kLrfDown] = ms_since(t0);
  return f;
}

}  // namespace vkt::fusion
