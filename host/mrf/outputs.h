// SPDX-License-Identifier: Apache-2.0
// What `vkterrain classify` and `vkterrain demo` write for a label grid (grid_spec.h
// orientation: row 0 ahead, col 0 left):
//   labels.npy  uint8, shape (rows, cols), class ids 0 road, 1 rough, 2 obstacle, 3 unknown
//   labels.png  000 Fig. 1 colours: road grey, rough brown, obstacle red, unknown black
//   map.pgm + map.yaml  the ROS map_server pair: obstacle occupied (0), road and rough free
//               (254), unknown unknown (205). The map frame is the sensor frame: image right
//               = x forward, image up = y left, origin [-half, -half, 0] (lower-left corner),
//               so pgm(r, c) = label(rows - 1 - c, r) (square grids only).
#pragma once
#include <cstdint>
#include <span>
#include <string>

namespace vkt::mrf {

struct OutputPaths {
  std::string npy, png, pgm, yaml;
};

// Creates `dir`; throws std::runtime_error "<path>: <what>" on I/O failure.
OutputPaths write_label_outputs(const std::string& dir, std::span<const uint8_t> labels, int rows,
                                int cols, float cell_m);

}  // namespace vkt::mrf
