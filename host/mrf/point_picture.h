// SPDX-License-Identifier: Apache-2.0
// A bird's-eye picture of one scan's points coloured by their point label (point_labels.h):
// the grid's square seen from above in the grid's orientation (forward up, left on the left),
// `px_per_m` pixels a metre on a white ground, later points drawn over earlier ones, and a
// legend strip below (road grey, rough brown, obstacle red, overhead blue; points outside
// the grid and invalid points are not drawn). `vkterrain classify --point-picture F.png`.
#pragma once
#include <span>

#include "host/grid/grid_spec.h"
#include "host/io/image.h"
#include "host/io/point_cloud.h"

namespace vkt::mrf {

// Throws std::invalid_argument when the sizes differ or px_per_m is not in 1..40.
io::RgbImage point_label_picture(std::span<const io::Point> points, std::span<const uint8_t> labels,
                                 const grid::GridSpec& grid, int px_per_m = 8);

}  // namespace vkt::mrf
