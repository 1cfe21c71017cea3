// SPDX-License-Identifier: Apache-2.0
// Per-point labels from the cell labels of the same scan (issue 26): every input point, in
// input order, gets 0 road ground, 1 rough ground, 2 obstacle, 3 overhead, 4 outside the grid
// (or |z| >= 2048 m, the grid's vertical extent) or 255 invalid (a non-finite coordinate).
//
// Method (host/mrf/README.md "Per-point labels" has the measured effect of each choice):
//  1. Per cell its lowest point, Zmin (quantised z, 2^-20 m, as the cell features quantise it).
//  2. Per cell a ground level G. Road or rough cell: the lowest Zmin of the road and rough
//     cells of the (2r+1) x (2r+1) window around it (r = ground_window_cells), or its own Zmin
//     when that is lower. Obstacle or unknown cell: the local ground surface S is the mean Zmin
//     of the road and rough cells of the (2R+1) x (2R+1) window (R = surface_window_cells);
//     G = the cell's own Zmin when that lies at most foot_tolerance_m above S (its lowest
//     return is the ground at the foot of a car or a wall), else S. A cell with no road or
//     rough cell in its window has no ground reference: G = its own Zmin.
//  3. A point of a road or rough cell is its cell's class up to ground_band_m above G (the MRF
//     judged the cell drivable: grass and kerbs stay ground), an obstacle above that. A point of
//     an obstacle or unknown cell that has a ground reference is rough ground up to
//     foot_band_m above G, an obstacle above.
//     Any point more than overhead_m above G is overhead (canopies, signs, roofs).
// Everything is integer arithmetic on the quantised z (32-bit on the GPU), so the Vulkan pass
// and the CPU reference give the same labels on every device and moment path.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "runtime/vkt.h"

namespace vkt {
class WorkerPool;
}

namespace vkt::mrf {

constexpr int kMaxSurfaceWindowCells = 4;  // 9 x 9: the GPU's 32-bit surface sum stays exact
constexpr uint8_t kPointRoad = 0, kPointRough = 1, kPointObstacle = 2, kPointOverhead = 3,
                  kPointOutside = 4, kPointInvalid = 255;

struct PointLabelOptions {
  int ground_window_cells = 1;  // r of the ground-level window (1: 3 x 3 cells)
  float ground_band_m = 0.25f;  // road/rough cells: ground up to this above G
  float foot_band_m = 0.1f;     // obstacle/unknown cells with a ground reference: ground up to this
  float overhead_m = 2.0f;      // overhead above this
  int surface_window_cells = 2;   // R of the surface window of obstacle/unknown cells (5 x 5)
  float foot_tolerance_m = 0.2f;  // an obstacle cell's Zmin at most this above S is its ground
  // Throws std::invalid_argument naming the bad value (window outside 0..24, surface window
  // outside 0..4, a height outside
  // 0..1000 m). Overhead is tested first: a band above it leaves no ground above overhead_m.
  void validate() const;
};

// The thresholds in units of 2^-20 m and the window, as the shaders take them.
struct PointLabelBands {
  int32_t window, ground, foot, overhead, surface, tolerance;
};
PointLabelBands point_label_bands(const PointLabelOptions& o);

// The CPU reference's per-cell working storage (its separable window passes), kept in the
// output so that a classifier that reuses its output allocates none of it again.
struct PointGroundLevel {
  int32_t level;   // the level the cell's points are measured from (2^-20 m)
  bool reference;  // a ground level from road/rough cells (else level = the cell's own Zmin)
};
struct PointLabelScratch {
  std::vector<int32_t> point_cell, point_z;  // per point: its cell (< 0: invalid, outside), z
  std::vector<int32_t> part_zmin;            // per pool part: its points' lowest z per cell
  std::vector<int32_t> zmin, ground_z, ground_high, count, low_r, low_s, high_s, count_s, pass32;
  std::vector<int64_t> sum, sum_s, pass64;
  std::vector<PointGroundLevel> levels;
};

struct PointLabelOutput {
  std::vector<uint8_t> labels;       // one per point
  std::vector<float> ground_height;  // rows x cols, m: G where the cell has a reference, else NaN
  PointLabelScratch scratch;         // point_labels_cpu's working storage, reused
};

// The CPU reference. cell_labels: rows x cols (0 road, 1 rough, 2 obstacle, 3 unknown).
// Throws std::invalid_argument when cell_labels is not the grid's size. With a pool, the
// per-point steps (binning with the lowest z per cell, labelling) are split over its parts by
// point ranges: the same labels and layer for any number of parts (integer minima).
void point_labels_cpu(std::span<const io::Point> points, std::span<const uint8_t> cell_labels,
                      const grid::GridSpec& grid, const PointLabelOptions& options,
                      PointLabelOutput& out, WorkerPool* pool = nullptr);
// The same labels and layer by the definition's loops over every cell's windows (as the shader
// runs them); point_labels_cpu gets the windows by separable passes instead (its 5 x 5 surface
// window costs 10 cells per cell, not 25 + 25). For the tests that hold the two equal.
void point_labels_cpu_direct(std::span<const io::Point> points,
                             std::span<const uint8_t> cell_labels, const grid::GridSpec& grid,
                             const PointLabelOptions& options, PointLabelOutput& out);

// The Vulkan pass: per-cell minimum (integer atomicMin), ground level, per-point labels packed
// four to a word. Allocated once for max_points; record() after the cell labels are written.
class PointLabelPass {
 public:
  PointLabelPass(Context& ctx, const grid::GridSpec& grid, const PointLabelOptions& options,
                 size_t max_points);
  // Throws std::invalid_argument for more than max_points points.
  void upload(std::span<const io::Point> points);
  // Instead of upload(): the next record() reads the `count` points another pass uploaded into
  // `points` (the classifier's cell-feature pass, when it bins the input points unchanged), so
  // a scan is uploaded once. `points` must outlive the recorded list. Throws for more than
  // max_points points or a buffer smaller than count.
  void use_points(const Buffer<io::Point>& points, size_t count);
  void record(CommandList& list, const Buffer<uint32_t>& cell_labels);
  // After the list ran: the labels of the uploaded points and the ground layer.
  void download(PointLabelOutput& out);
  size_t max_points() const { return max_points_; }

 private:
  grid::GridSpec grid_;
  PointLabelBands bands_;
  size_t max_points_;
  uint32_t n_, points_ = 0;
  Buffer<io::Point> points_buf_;
  const Buffer<io::Point>* source_ = &points_buf_;  // points_buf_, or use_points()'s buffer
  Buffer<int32_t> cell_min_, ground_;
  Buffer<uint32_t> packed_;
  Kernel min_k_, ground_k_, label_k_;
  std::vector<uint32_t> packed_host_;
  std::vector<int32_t> ground_host_;
};

// Convenience for tests: one scan through a fresh pass.
void point_labels_vulkan(Context& ctx, std::span<const io::Point> points,
                         std::span<const uint8_t> cell_labels, const grid::GridSpec& grid,
                         const PointLabelOptions& options, PointLabelOutput& out);

}  // namespace vkt::mrf
