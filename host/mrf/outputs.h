// SPDX-License-Identifier: Apache-2.0
// What `vkterrain classify` and `vkterrain demo` write for a label grid (grid_spec.h
// orientation: row 0 ahead, col 0 left):
//   labels.npy  uint8, shape (rows, cols), class ids 0 road, 1 rough, 2 obstacle, 3 unknown
//   labels.png  000 Fig. 1 colours: road grey, rough brown, obstacle red, unknown black
//   map.pgm + map.yaml  the ROS map_server pair: obstacle occupied (0), road and rough free
//               (254), unknown unknown (205). The map frame is the sensor frame: image right
//               = x forward, image up = y left, origin [-half, -half, 0] (lower-left corner),
//               so pgm(r, c) = label(rows - 1 - c, r) (square grids only).
// With layers (`classify --layers`), one float32 or int32 .npy per layer, each (rows, cols) in
// labels.npy's orientation, the same origin and resolution as map.yaml, which names them under
// `layers:` (map_server ignores the key):
//   ground_height.npy  float32 m, the ground level G of the per-point labels (point_labels.h):
//                      the lowest return of the road/rough cells around; NaN without one
//   max_height.npy     float32 m, the highest return of the cell; NaN in an empty cell
//   point_count.npy    int32, returns in the cell
//   posterior.npy      float32, (rows, cols, 3): the fraction of the posterior sweeps (gibbs.h,
//                      the posterior counts; --posterior-sweeps K) in which the cell was road,
//                      rough, obstacle: a per-cell uncertainty (1 - the largest: how unsure);
//                      NaN in unknown cells. Written when the classifier made it.
// (heights in the sensor frame, z up, every valid return of the scan, before any filter).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"

namespace vkt::mrf {

struct OutputPaths {
  std::string npy, png, pgm, yaml;
  std::string point_labels;         // point_labels.npy, when written (atomic_outputs.h)
  std::vector<std::string> layers;  // the layer files written, in the order above
};

struct CellLayers {
  std::vector<float> ground_height, max_height;
  std::vector<int32_t> point_count;
  std::vector<float> posterior;  // rows x cols x 3, or empty (no posterior.npy)
};
// max_height and point_count of the scan's points (finite, inside the grid, |z| < 2048 m), the
// given ground_height (rows x cols) and posterior (rows x cols x 3, or empty).
CellLayers cell_layers(std::span<const io::Point> points, std::span<const float> ground_height,
                       const grid::GridSpec& grid, std::span<const float> posterior = {});
// The same into `out`, reusing its vectors' storage (no allocation once they are large enough).
void cell_layers_into(std::span<const io::Point> points, std::span<const float> ground_height,
                      const grid::GridSpec& grid, std::span<const float> posterior,
                      CellLayers& out);

// Creates `dir`; throws std::runtime_error "<path>: <what>" on I/O failure.
OutputPaths write_label_outputs(const std::string& dir, std::span<const uint8_t> labels, int rows,
                                int cols, float cell_m, const CellLayers* layers = nullptr);

}  // namespace vkt::mrf
