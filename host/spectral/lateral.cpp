// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/lateral.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "host/spectral/road_profile.h"

namespace vkt::spectral {

void ScanGeometry::validate() const {
  if (!std::isfinite(height_m)) throw std::invalid_argument("scan: height must be finite");
  if (!(roi_m > 0) || !std::isfinite(roi_m))
    throw std::invalid_argument("scan: region of interest must be a positive width");
  if (!(std::abs(tilt_rad) < 1.5))
    throw std::invalid_argument("scan: tilt must lie within (-1.5, 1.5) rad");
  if (samples < 2) throw std::invalid_argument("scan: need at least 2 samples per profile");
}

LateralPoints lateral_points(std::span<const double> ranges, std::span<const double> angles,
                             const ScanGeometry& g) {
  g.validate();
  if (ranges.size() != angles.size()) {
    throw std::invalid_argument("scan: " + std::to_string(ranges.size()) + " ranges but " +
                                std::to_string(angles.size()) + " beam angles");
  }
  std::vector<std::pair<double, double>> pts;
  const double ct = std::cos(g.tilt_rad);
  for (size_t i = 0; i < ranges.size(); ++i) {
    double r = ranges[i], th = angles[i];
    if (!std::isfinite(th))
      throw std::invalid_argument("scan: beam angle " + std::to_string(i) + " is not finite");
    if (!(r > 0) || !std::isfinite(r)) continue;  // no return
    double x = r * std::sin(th);
    if (std::abs(x) > 0.5 * g.roi_m) continue;
    pts.emplace_back(x, g.height_m - r * std::cos(th) * ct);
  }
  std::sort(pts.begin(), pts.end());
  LateralPoints out;
  for (auto& [x, z] : pts) out.x.push_back(x), out.z.push_back(z);
  return out;
}

std::vector<double> lateral_profile(std::span<const double> ranges, std::span<const double> angles,
                                    const ScanGeometry& g) {
  auto p = lateral_points(ranges, angles, g);
  if (p.x.size() < 2) {
    throw std::invalid_argument("scan: " + std::to_string(p.x.size()) +
                                " valid returns in the region of interest (need 2)");
  }
  return resample_uniform(p.x, p.z, -0.5 * g.roi_m + 0.5 * g.dx(), g.dx(), g.samples);
}

std::vector<float> lateral_profiles(std::span<const double> ranges, size_t beams,
                                    std::span<const double> angles, const ScanGeometry& g) {
  if (beams == 0 || ranges.size() % beams != 0)
    throw std::invalid_argument("scan: ranges are not scans x beams");
  std::vector<float> out;
  out.reserve(ranges.size() / beams * g.samples);
  for (size_t s = 0; s < ranges.size() / beams; ++s) {
    try {
      auto prof = lateral_profile(ranges.subspan(s * beams, beams), angles, g);
      out.insert(out.end(), prof.begin(), prof.end());
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("scan " + std::to_string(s) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace vkt::spectral
