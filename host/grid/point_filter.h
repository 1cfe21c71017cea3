// SPDX-License-Identifier: Apache-2.0
// The class model's point filter (ClassModel::max_z): points above max_z in the sensor frame
// are left out before binning, in training and in classification alike.
#pragma once
#include <span>
#include <vector>

#include "host/io/point_cloud.h"

namespace vkt::grid {

// out = the points of `in` whose z is not above max_z (NaN z kept: binning drops and counts
// them); out's storage is reused. With max_z = +inf out is a copy of in.
void keep_points_below(std::span<const io::Point> in, float max_z, std::vector<io::Point>& out);

}  // namespace vkt::grid
