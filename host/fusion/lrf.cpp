// SPDX-License-Identifier: Apache-2.0
// The laser scanners' features (sensor_features.h): one lateral profile per scan, one PSD per
// scan, their mean per 4 m patch.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "host/fusion/sensor_features.h"

namespace vkt::fusion {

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

namespace {

double lateral_dx(const LrfGeometry& g, const FeatureConfig& c) {
  return g.roi_m / double(c.lateral_samples);
}

SensorFeatures lrf_features(const DriveInput& d, const std::vector<float>& ranges,
                            const std::vector<double>& t, const LrfGeometry& g,
                            const char* region) {
  const FeatureConfig& c = d.config;
  std::vector<size_t> kept;
  std::vector<float> profiles = lateral_profiles(ranges, g, c.lateral_samples, kept);
  std::vector<float> psd = binned_psd(d.ctx, profiles, c.lateral_samples, lateral_dx(g, c),
                                      c.lrf_grid, d.profiler, region);
  std::vector<int32_t> row_patch(kept.size());
  for (size_t r = 0; r < kept.size(); ++r) row_patch[r] = patch_at(d, t[kept[r]], g.footprint_m);
  SensorFeatures out = patch_mean_rows(psd, c.lrf_grid.count(), row_patch, d.patches);
  if (c.psd_db) psd_to_db(out.x);
  return out;
}

// One scanner's scans of the patch (PatchInput::*scans) -> the mean of their PSDs, one row.
class LrfStage : public PatchFeatureStage {
 public:
  LrfStage(Context* ctx, const FeatureConfig& c, const LrfGeometry& g,
           const std::vector<float> PatchInput::*scans)
      : c_(c), g_(g), scans_(scans), psd_(ctx, c.lateral_samples, lateral_dx(g, c), c.lrf_grid) {}
  std::vector<float> run(const PatchInput& p) override {
    const std::vector<float>& ranges = p.*scans_;
    if (ranges.size() % size_t(g_.beams))
      throw std::invalid_argument("patch: scans are not rows of the beam count");
    std::vector<size_t> kept;
    std::vector<float> profiles = lateral_profiles(ranges, g_, c_.lateral_samples, kept);
    std::vector<float> psd = psd_.run(profiles, kept.size());
    SensorFeatures mean =
        patch_mean_rows(psd, c_.lrf_grid.count(), std::vector<int32_t>(kept.size(), 0), 1);
    if (c_.psd_db) psd_to_db(mean.x);
    return mean.x;
  }

 private:
  FeatureConfig c_;
  LrfGeometry g_;
  const std::vector<float> PatchInput::*scans_;
  PsdPlans psd_;
};

SensorFeatures lrf_forward_features(const DriveInput& d) {
  return lrf_features(d, d.log.lrf_fwd, d.log.lrf_fwd_t, d.log.fwd_geo, "lrf1_psd");
}

SensorFeatures lrf_down_features(const DriveInput& d) {
  return lrf_features(d, d.log.lrf_down, d.log.lrf_down_t, d.log.down_geo, "lrf2_psd");
}

std::unique_ptr<PatchFeatureStage> lrf_forward_stage(Context* ctx, const FeatureConfig& c,
                                                     const SensorRig& rig) {
  return std::make_unique<LrfStage>(ctx, c, rig.fwd_geo, &PatchInput::lrf_fwd);
}

std::unique_ptr<PatchFeatureStage> lrf_down_stage(Context* ctx, const FeatureConfig& c,
                                                  const SensorRig& rig) {
  return std::make_unique<LrfStage>(ctx, c, rig.down_geo, &PatchInput::lrf_down);
}

}  // namespace

const SensorFeatureCode kLrfForwardFeatures{lrf_forward_features, lrf_forward_stage};
const SensorFeatureCode kLrfDownFeatures{lrf_down_features, lrf_down_stage};

}  // namespace vkt::fusion
