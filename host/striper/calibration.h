// SPDX-License-Identifier: Apache-2.0
// Striper calibration: the laser-plane homography H that maps an image point (u = column,
// v = row, pixel centres at integer coordinates) to laser-plane coordinates (x, y):
//   [X, Y, W]^T = H [u, v, 1]^T,  x = X / W (lateral, m, positive left),  y = Y / W (height, m).
// Read from the calibration.json that `vkterrain simulate striper` writes beside its images
// (key "homography": 3 rows of 3 numbers; "width", "height": the image size it belongs to).
#pragma once
#include <array>
#include <string>

namespace vkt::striper {

struct Calibration {
  std::array<double, 9> h{};  // row-major
  int width = 640, height = 480;

  // Laser-plane point of image point (u, v); false where W is 0 or the result not finite.
  bool to_plane(double u, double v, double& x, double& y) const;
};

// Throws std::runtime_error "<path>: <what is wrong>" (missing file, not JSON, no or malformed
// homography, singular or non-finite matrix, bad image size).
Calibration read_calibration(const std::string& path);

}  // namespace vkt::striper
