// SPDX-License-Identifier: Apache-2.0
// Lateral road profiles from a laser range finder (seed 001 Sec. 2.3.2, 3.1). A scan is a set
// of ranges r_i (m) at known beam angles theta_i (radians from the scanner's downward axis,
// positive to the right). For a scanner at height H whose scan plane is tilted forward by
// `tilt` (0: the downward LRF2; the roof LRF1 looks ahead), each return is
//   z_i = H - r_i cos(theta_i) cos(tilt)   (height above the reference floor; 001 Eq. 2)
//   x_i = r_i sin(theta_i)                 (lateral position; 001 Eq. 3)
// Points with |x| > roi/2 (1.3 m wide region of interest by default) or without a valid return
// (r <= 0, NaN, inf) are dropped; the rest, sorted by x, are linearly interpolated onto
// `samples` uniform positions x_j = -roi/2 + (j + 1/2) roi / samples (64: about 2 cm, as in
// 001), edge values held beyond the outermost returns. The result feeds the PSD at
// dx = roi / samples.
#pragma once
#include <span>
#include <vector>

namespace vkt::spectral {

struct ScanGeometry {
  double height_m = 2.2;  // H, 001's LRF2
  double roi_m = 1.3;
  double tilt_rad = 0.0;
  size_t samples = 64;
  void validate() const;
  double dx() const { return roi_m / double(samples); }
};

struct LateralPoints {
  std::vector<double> x, z;  // sorted by x, within the region of interest
};

LateralPoints lateral_points(std::span<const double> ranges, std::span<const double> angles,
                             const ScanGeometry& geometry);
// One scan -> geometry.samples heights. Throws if fewer than 2 returns fall in the ROI.
std::vector<double> lateral_profile(std::span<const double> ranges, std::span<const double> angles,
                                    const ScanGeometry& geometry);
// scans x beams ranges (row-major) -> scans x samples float heights.
std::vector<float> lateral_profiles(std::span<const double> ranges, size_t beams,
                                    std::span<const double> angles, const ScanGeometry& geometry);

}  // namespace vkt::spectral
