// SPDX-License-Identifier: Apache-2.0
#include "host/striper/calibration.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace vkt::striper {

bool Calibration::to_plane(double u, double v, double& x, double& y) const {
  double X = h[0] * u + h[1] * v + h[2], Y = h[3] * u + h[4] * v + h[5],
         W = h[6] * u + h[7] * v + h[8];
  if (W == 0) return false;
  x = X / W;
  y = Y / W;
  return std::isfinite(x) && std::isfinite(y);
}

Calibration read_calibration(const std::string& path) {
  if (!std::filesystem::exists(path))
    throw std::runtime_error(path + ": calibration file not found");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": not valid JSON");
  }
  if (!j.is_object() || !j.contains("homography"))
    throw std::runtime_error(path + ": no \"homography\" (3 x 3 numbers) in the calibration");
  const auto& hm = j["homography"];
  if (!hm.is_array() || hm.size() != 3)
    throw std::runtime_error(path + ": \"homography\" must have 3 rows");
  Calibration c;
  for (int r = 0; r < 3; ++r) {
    if (!hm[r].is_array() || hm[r].size() != 3)
      throw std::runtime_error(path + ": \"homography\" rows must hold 3 numbers");
    for (int k = 0; k < 3; ++k) {
      if (!hm[r][k].is_number())
        throw std::runtime_error(path + ": \"homography\" holds a non-number");
      c.h[r * 3 + k] = hm[r][k].get<double>();
      if (!std::isfinite(c.h[r * 3 + k]))
        throw std::runtime_error(path + ": \"homography\" is not finite");
    }
  }
  const auto& h = c.h;
  double det = h[0] * (h[4] * h[8] - h[5] * h[7]) - h[1] * (h[3] * h[8] - h[5] * h[6]) +
               h[2] * (h[3] * h[7] - h[4] * h[6]);
  if (!(std::abs(det) > 1e-300)) throw std::runtime_error(path + ": \"homography\" is singular");
  if (j.contains("width") || j.contains("height")) {
    if (!j.value("width", nlohmann::json()).is_number_integer() ||
        !j.value("height", nlohmann::json()).is_number_integer())
      throw std::runtime_error(path + ": \"width\" and \"height\" must be integers");
    // Checked as the 64-bit integers JSON holds, before narrowing to int: get<int>() would
    // wrap 4294967936 to 640 and let a corrupt size through.
    auto in_range = [](const nlohmann::json& v) {
      if (v.is_number_unsigned()) return v.get<uint64_t>() >= 1 && v.get<uint64_t>() <= 16384;
      return v.get<int64_t>() >= 1 && v.get<int64_t>() <= 16384;
    };
    if (!in_range(j["width"]) || !in_range(j["height"]))
      throw std::runtime_error(path + ": image size out of range");
    const int64_t w = j["width"].get<int64_t>(), hgt = j["height"].get<int64_t>();
    c.width = static_cast<int>(w);
    c.height = static_cast<int>(hgt);
  }
  return c;
}

}  // namespace vkt::striper
