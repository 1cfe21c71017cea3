// SPDX-License-Identifier: Apache-2.0
#include "host/io/remission.h"

#include <algorithm>

namespace vkt::io {
namespace {

// The divisor and name of the smallest of the three scales that holds `max`.
void set_range(RemissionScale& s, float max, bool reflectivity) {
  s.input_max = max;
  if (!reflectivity && max <= 1.0f) {
    s.input = "0-1", s.divisor = 1.0f;
  } else if (max <= 255.0f) {
    s.input = "0-255", s.divisor = 255.0f;
  } else {
    s.input = "0-65535", s.divisor = 65535.0f;
  }
}

}  // namespace

RemissionScale choose_remission_scale(std::span<const Point> points,
                                      std::span<const float> reflectivity) {
  RemissionScale s;
  float max_reflectivity = 0.0f;
  if (reflectivity.size() == points.size())
    for (float v : reflectivity) max_reflectivity = std::max(max_reflectivity, v);
  if (max_reflectivity > 0.0f) {
    s.source = "reflectivity";
    set_range(s, max_reflectivity, true);
    return s;
  }
  float max_intensity = 0.0f;
  for (const Point& p : points) max_intensity = std::max(max_intensity, p.intensity);
  set_range(s, max_intensity, false);
  return s;
}

RemissionScale normalise_remission(PointCloud& points, std::span<const float> reflectivity) {
  RemissionScale s = choose_remission_scale(points, reflectivity);
  if (s.source == "reflectivity") {
    for (size_t i = 0; i < points.size(); ++i) points[i].intensity = reflectivity[i] / s.divisor;
  } else if (s.divisor != 1.0f) {
    for (Point& p : points) p.intensity /= s.divisor;
  }
  return s;
}

}  // namespace vkt::io
