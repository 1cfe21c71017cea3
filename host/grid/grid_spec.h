// SPDX-License-Identifier: Apache-2.0
// The terrain grid of pipeline A: a square of size_m x size_m metres centred on the sensor,
// cut into cells of cell_m x cell_m metres (cells_per_side() = round(size_m / cell_m)).
//
// ORIENTATION (the one used by truth, features, labels, PNG, PGM and .npy everywhere):
// sensor frame x forward, y left, z up. Grids are row-major, rows x cols, and drawn as a map
// seen from above with the vehicle's forward direction up:
//   row 0 is the far edge ahead (largest x); rows increase backwards (decreasing x);
//   col 0 is the left edge (largest y);       cols increase to the right (decreasing y).
//   row = floor((half - x) * inv_cell),  col = floor((half - y) * inv_cell),
//   half = cells_per_side() * cell_m / 2, inv_cell = 1 / cell_m (float; products in float,
//   no fma, so the CPU and every GPU put a point in the same cell).
// A point is in the grid when 0 <= row, col < cells_per_side(); points outside (and points
// with NaN/Inf coordinates) are dropped and counted.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>

namespace vkt::grid {

struct GridSpec {
  float size_m = 100.0f;  // side of the square, 10 .. 200 m
  float cell_m = 0.5f;    // side of a cell, >= 0.1 m
  // Half-width of the window of the height_above_ground feature (cell_features.h): the window
  // is (2r+1) x (2r+1) cells with r = round(ground_window_m / cell_m), 0 <= r <= 24
  // (default 1.5 m: r = 3 at 0.5 m cells, a 3.5 m x 3.5 m window).
  float ground_window_m = 1.5f;
  // Overhead cut: a point more than height_cap_m above the lowest point of its cell is left out
  // of that cell's features (canopies, roofs, signs over the ground; seed 000's grid is about
  // what a vehicle can drive under or into). Relative to each cell's own lowest return, so no
  // ground is dropped for lying above the sensor's level (hills). +inf: every point counts.
  float height_cap_m = INFINITY;
  int cells_per_side() const { return int(std::lround(double(size_m) / double(cell_m))); }
  float half_extent() const { return float(cells_per_side()) * cell_m * 0.5f; }
  float inv_cell() const { return 1.0f / cell_m; }
  int ground_window_cells() const {
    return int(std::lround(double(ground_window_m) / double(cell_m)));
  }
  static constexpr int kMaxGroundWindowCells = 24;
  // height_cap_m in units of 2^-20 m (the quantised Z of cell_features.h), saturated: points
  // whose Z exceeds the cell's lowest Z by more than this are left out.
  int64_t height_cap_z() const {
    return std::isfinite(height_cap_m) ? int64_t(std::llround(double(height_cap_m) * 1048576.0))
                                       : int64_t(1) << 40;
  }
  // Throws std::invalid_argument naming the bad value (size outside 10..200, cell < 0.1,
  // a cell larger than the grid, a ground window that is negative or wider than
  // kMaxGroundWindowCells cells, or a height cap that is not > 0).
  void validate() const;
  // Centre of cell (row, col) in the sensor frame.
  float cell_center_x(int row) const { return half_extent() - (float(row) + 0.5f) * cell_m; }
  float cell_center_y(int col) const { return half_extent() - (float(col) + 0.5f) * cell_m; }
};

// Linear cell index row * n + col, or -1 when the point is outside the grid or not finite, with
// the grid's constants taken once (GridSpec derives cells_per_side() with an lround and
// inv_cell() with a division each call: the binning loops over every point of a scan use one
// CellIndexer). The exact operations are mirrored by shaders/grid_cell.glsl (bin_points_count).
struct CellIndexer {
  explicit CellIndexer(const GridSpec& g)
      : n(g.cells_per_side()), half(g.half_extent()), inv(g.inv_cell()) {}
  int64_t index(float x, float y) const {
    if (!std::isfinite(x) || !std::isfinite(y)) return -1;
    const float u = (half - x) * inv;  // rounded per operation (-ffp-contract=off)
    const float v = (half - y) * inv;
    if (!(u >= 0.0f && u < float(n) && v >= 0.0f && v < float(n))) return -1;
    const int row = int(u), col = int(v);
    if (row >= n || col >= n) return -1;
    return int64_t(row) * n + col;
  }
  int n;
  float half, inv;
};

// The same for one point (a loop over many uses a CellIndexer).
inline int64_t cell_index(const GridSpec& g, float x, float y) {
  return CellIndexer(g).index(x, y);
}

}  // namespace vkt::grid
