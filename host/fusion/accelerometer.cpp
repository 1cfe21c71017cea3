// SPDX-License-Identifier: Apache-2.0
// The accelerometer's features (sensor_features.h): the road profile from the quarter car's
// inverse, one PSD per 4 m patch.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "host/fusion/road_models.h"
#include "host/fusion/sensor_features.h"

namespace vkt::fusion {
namespace {

// Patch PSD rows -> features: the bins above accel_n_hi to the floor, then dB (both paths).
void finish_accel_psd(std::vector<float>& psd, const FeatureConfig& c) {
  band_limit_psd(psd, c.accel_grid, c.accel_n_hi);
  if (c.psd_db) psd_to_db(psd);
}

double profile_dx(const FeatureConfig& c) { return kPatchLength / double(c.profile_samples); }

// The per-patch path's input is the patch's road profile (the quarter-car inverse runs on the
// host before it).
class AccelerometerStage : public PatchFeatureStage {
 public:
  AccelerometerStage(Context* ctx, const FeatureConfig& c)
      : c_(c), psd_(ctx, c.profile_samples, profile_dx(c), c.accel_grid) {}
  std::vector<float> run(const PatchInput& p) override {
    if (p.road.size() != c_.profile_samples)
      throw std::invalid_argument("patch: road profile has " + std::to_string(p.road.size()) +
                                  " samples, expected " + std::to_string(c_.profile_samples));
    std::vector<float> f = psd_.run(p.road, 1);
    finish_accel_psd(f, c_);
    return f;
  }

 private:
  FeatureConfig c_;
  PsdPlans psd_;
};

SensorFeatures accelerometer_features(const DriveInput& d) {
  const DriveLog& log = d.log;
  const FeatureConfig& c = d.config;
  std::vector<double> a(log.accel.begin(), log.accel.end());
  std::vector<double> y;
  {
    Profiler::CpuScope s(d.profiler, "quarter_car_inverse");
    y = quarter_car_inverse(QuarterCar{}, a, log.accel_hz);
    if (c.accel_f_hi_hz > 0) lowpass_zero_phase(y, log.accel_hz, c.accel_f_hi_hz);
  }
  // Uniform resampling in x: x is non-decreasing (flat while stopped); interpolate between the
  // last sample at or before and the first after.
  const std::vector<double>& x = d.x;
  size_t L = c.profile_samples;
  double dx = profile_dx(c);
  std::vector<float> profiles(d.patches * L);
  size_t k = 0;
  for (size_t j = 0; j < d.patches; ++j)
    for (size_t m = 0; m < L; ++m) {
      double q = double(j) * kPatchLength + double(m) * dx;
      while (k + 1 < x.size() && x[k + 1] <= q) ++k;
      size_t k1 = std::min(x.size() - 1, k + 1);
      double span = x[k1] - x[k], f = span > 0 ? std::clamp((q - x[k]) / span, 0.0, 1.0) : 0.0;
      profiles[j * L + m] = float(y[k] + f * (y[k1] - y[k]));
    }
  SensorFeatures out;
  out.x = binned_psd(d.ctx, profiles, L, dx, c.accel_grid, d.profiler, "accel_psd");
  finish_accel_psd(out.x, c);
  out.dims = uint32_t(c.accel_grid.count());
  for (size_t j = 0; j < d.patches; ++j) out.patch.push_back(int32_t(j));
  return out;
}

std::unique_ptr<PatchFeatureStage> accelerometer_stage(Context* ctx, const FeatureConfig& c,
                                                       const SensorRig&) {
  return std::make_unique<AccelerometerStage>(ctx, c);
}

}  // namespace

const SensorFeatureCode kAccelerometerFeatures{accelerometer_features, accelerometer_stage};

}  // namespace vkt::fusion
