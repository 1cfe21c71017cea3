// SPDX-License-Identifier: Apache-2.0
#include "host/grid/point_filter.h"

namespace vkt::grid {

void keep_points_below(std::span<const io::Point> in, float max_z, std::vector<io::Point>& out) {
  out.resize(in.size());
  size_t n = 0;
  for (const io::Point& p : in) {
    out[n] = p;
    n += !(p.z > max_z);  // branch-free: NaN z is kept
  }
  out.resize(n);
}

}  // namespace vkt::grid
