// SPDX-License-Identifier: Apache-2.0
// Radians per degree, once for the code that takes angles in degrees (the simulators' sensor
// mounts, scan lines and camera pitch): `angle_deg * kDeg`.
#pragma once
#include <numbers>

namespace vkt {

inline constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace vkt
