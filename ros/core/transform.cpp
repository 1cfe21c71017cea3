// SPDX-License-Identifier: Apache-2.0
#include "ros/core/transform.h"

#include <cmath>
#include <limits>

namespace vkt::ros {

void pose_of(const RigidTransform& t, double m[12]) {
  const double* q = t.rotation;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(n > 0) || !std::isfinite(n)) {
    for (int k = 0; k < 12; ++k) m[k] = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  const double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
  m[0] = 1 - 2 * (y * y + z * z);
  m[1] = 2 * (x * y - z * w);
  m[2] = 2 * (x * z + y * w);
  m[4] = 2 * (x * y + z * w);
  m[5] = 1 - 2 * (x * x + z * z);
  m[6] = 2 * (y * z - x * w);
  m[8] = 2 * (x * z - y * w);
  m[9] = 2 * (y * z + x * w);
  m[10] = 1 - 2 * (x * x + y * y);
  for (int i = 0; i < 3; ++i) m[4 * i + 3] = t.translation[i];
}

RigidTransform transform_of(const double m[12]) {
  auto r = [m](int i, int j) { return m[4 * i + j]; };
  RigidTransform t;
  for (int i = 0; i < 3; ++i) t.translation[i] = r(i, 3);
  const double trace = r(0, 0) + r(1, 1) + r(2, 2);
  double x, y, z, w;
  if (trace > r(0, 0) && trace > r(1, 1) && trace > r(2, 2)) {
    const double s = 2 * std::sqrt(1 + trace);  // 4 w
    w = s / 4;
    x = (r(2, 1) - r(1, 2)) / s;
    y = (r(0, 2) - r(2, 0)) / s;
    z = (r(1, 0) - r(0, 1)) / s;
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    const double s = 2 * std::sqrt(1 + r(0, 0) - r(1, 1) - r(2, 2));  // 4 x
    w = (r(2, 1) - r(1, 2)) / s;
    x = s / 4;
    y = (r(0, 1) + r(1, 0)) / s;
    z = (r(0, 2) + r(2, 0)) / s;
  } else if (r(1, 1) >= r(2, 2)) {
    const double s = 2 * std::sqrt(1 + r(1, 1) - r(0, 0) - r(2, 2));  // 4 y
    w = (r(0, 2) - r(2, 0)) / s;
    x = (r(0, 1) + r(1, 0)) / s;
    y = s / 4;
    z = (r(1, 2) + r(2, 1)) / s;
  } else {
    const double s = 2 * std::sqrt(1 + r(2, 2) - r(0, 0) - r(1, 1));  // 4 z
    w = (r(1, 0) - r(0, 1)) / s;
    x = (r(0, 2) + r(2, 0)) / s;
    y = (r(1, 2) + r(2, 1)) / s;
    z = s / 4;
  }
  const double sign = w < 0 ? -1 : 1;
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  t.rotation[0] = sign * x / n;
  t.rotation[1] = sign * y / n;
  t.rotation[2] = sign * z / n;
  t.rotation[3] = sign * w / n;
  return t;
}

}  // namespace vkt::ros
