// SPDX-License-Identifier: Apache-2.0
// The map of a whole drive in the world frame (`classify --temporal --map-out DIR`): each
// frame's labelled cells (not unknown) are moved by the frame's pose into world cells of the
// grid's cell size, the latest frame's label winning. Written as
//   labels.npy  uint8 (rows, cols), drawn as a ROS map: row 0 the largest world y, col 0 the
//               smallest world x (NOT the sensor grid's orientation: the world has no forward);
//   labels.png  the same in 000 Fig. 1 colours; map.pgm + map.yaml the map_server pair, origin
//               the lower-left corner in the world frame (of the first frame's sensor for a
//               sequence folder).
// With layers (`--map-out DIR --layers`), the per-point issue's cell layers of the same frames,
// moved alike (the frame whose label won gives the cell's values): ground_height.npy and
// max_height.npy float32, heights in the WORLD frame (z of the pose applied to the cell's
// centre at the layer's sensor-frame height; NaN where the frame had none), point_count.npy
// int32 (the frame's own returns in its cell).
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
#include "host/mrf/outputs.h"

namespace vkt::temporal {

class DriveMap {
 public:
  static constexpr int kTile = 64;
  explicit DriveMap(const grid::GridSpec& grid, int max_cells_per_side = 20000,
                    bool layers = false);
  // labels (and with layers, the frame's cell layers): rows x cols in the sensor grid of the
  // frame whose pose is sensor_to_world.
  void add(std::span<const uint8_t> labels, int rows, int cols, const io::Pose& sensor_to_world,
           const mrf::CellLayers* layers = nullptr);
  // Throws std::runtime_error naming the directory or file on I/O failure or an oversized map.
  void write(const std::string& dir) const;
  size_t cells() const;  // world cells labelled so far

 private:
  grid::GridSpec grid_;
  int max_side_;
  bool layers_;
  struct Tile {
    std::vector<uint8_t> label;      // kTile^2, 3 = none yet
    std::vector<float> ground, top;  // with layers: world heights
    std::vector<int32_t> count;
  };
  std::unordered_map<int64_t, Tile> tiles_;
  int64_t lo_i_ = INT64_MAX, hi_i_ = INT64_MIN, lo_j_ = INT64_MAX, hi_j_ = INT64_MIN;
};

}  // namespace vkt::temporal
