// SPDX-License-Identifier: Apache-2.0
// The map of a whole drive in the world frame (`classify --temporal --map-out DIR`): each
// frame's labelled cells (not unknown) are moved by the frame's pose into world cells of the
// grid's cell size, the latest frame's label winning. Written as
//   labels.npy  uint8 (rows, cols), drawn as a ROS map: row 0 the largest world y, col 0 the
//               smallest world x (NOT the sensor grid's orientation: the world has no forward);
//   labels.png  the same in 000 Fig. 1 colours; map.pgm + map.yaml the map_server pair, origin
//               the lower-left corner in the world frame (of the first frame's sensor for a
//               sequence folder).
// The map grows with the area driven (one byte a world cell seen, in tiles of 64 x 64 cells);
// it is bounded by max_cells_per_side and refuses to grow beyond it (a clear error at write).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/sequence.h"

namespace vkt::temporal {

class DriveMap {
 public:
  static constexpr int kTile = 64;
  explicit DriveMap(const grid::GridSpec& grid, int max_cells_per_side = 20000);
  // labels: rows x cols in the sensor grid of the frame whose pose is sensor_to_world.
  void add(std::span<const uint8_t> labels, int rows, int cols, const io::Pose& sensor_to_world);
  // Throws std::runtime_error naming the directory or file on I/O failure or an oversized map.
  void write(const std::string& dir) const;
  size_t cells() const;  // world cells labelled so far

 private:
  grid::GridSpec grid_;
  int max_side_;
  std::unordered_map<int64_t, std::vector<uint8_t>> tiles_;  // kTile^2 labels, 3 = none yet
  int64_t lo_i_ = INT64_MAX, hi_i_ = INT64_MIN, lo_j_ = INT64_MAX, hi_j_ = INT64_MIN;
};

}  // namespace vkt::temporal
