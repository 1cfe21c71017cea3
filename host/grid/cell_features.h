// Cell features of pipeline A (000 Sec. III): points are binned into the sensor-centred grid
// (grid_spec.h for the orientation) and every cell gets kCellFeatureCount features, count first:
//
//   0 count               number of points in the cell
//   1 mean_height         mean z (m, sensor frame)
//   2 height_std          population standard deviation of z: sqrt(sum (z - mean)^2 / n)
//   3 height_range        max z - min z
//   4 height_disturbance  "local height disturbance" (000 cites its ref. [12] for it; we take
//                         the usual reading: roughness left after removing the local slope):
//                         RMS residual of z about a least-squares plane z = m + a dx + b dy
//                         through the cell's points (dx, dy from the points' mean x, y),
//                         ridge-regularised with lambda = n * (0.05 m)^2 on a and b so that
//                         the collinear points of one scan ring give a stable, flat fit.
//                         (Residual from the centred moments in closed form: two passes.)
//   5 max_step            largest |mean_height - mean_height of an 8-neighbour| over the
//                         occupied neighbours (cells outside the grid are not neighbours).
//   6 height_above_ground max z of the cell - the lowest min z over the occupied cells of the
//                         (2r+1) x (2r+1) window centred on it (the cell included, cells outside
//                         the grid left out), r = GridSpec::ground_window_cells() (default
//                         1.5 m: 3 cells of 0.5 m, a 3.5 m window). Sparse returns on top of a
//                         rock or a bush look flat to features 2..5; this one sees them stand
//                         above the ground around them. Exact (min/max and one subtraction), so
//                         the GPU equals the CPU bit for bit.
// An empty cell has every feature 0 (count 0 marks it; the MRF calls it unknown).
// Points outside the grid or with NaN/Inf x, y, z are dropped and counted (dropped_points).
//
// GPU (no float atomics), one recorded list: two fills (features 0, extents +inf) ->
// bin_points_count (cell per point, integer atomic count; the value returned is the point's
// rank in its cell) -> bin_points_scan (exclusive prefix sum: per-cell offsets; it also clears
// the counts for the next scan) -> bin_points_scatter (recomputes the cell, puts x, y, z at
// offsets[cell] + rank: no second atomic) -> cell_features (2-D, one invocation per occupied
// cell, two passes over its points: features 0..4 and the cell's min z, mean, max z) ->
// cell_features_step (2-D, features 5 and 6 of occupied cells by direct loops over the
// neighbours and the window). No integer division in a per-invocation path (llvmpipe
// scalarises it). Counts are exact, dropped points = points - the sum of the counts; the
// order inside a cell is that of the atomics, so float sums may differ from the CPU in the
// last bits (tests: 1e-5 relative); features 5 and 6 are exact.
#pragma once
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "runtime/vkt.h"

namespace vkt::grid {

constexpr int kCellFeatureCount = 7;
enum CellFeature : int {
  kCount, kMeanHeight, kHeightStd, kHeightRange, kHeightDisturbance, kMaxStep, kHeightAboveGround
};
// Ridge parameter of height_disturbance: lambda = n * kDisturbanceRidge (m^2).
constexpr float kDisturbanceRidge = 0.0025f;

std::vector<std::string> cell_feature_names();  // in order, "count" first
int cell_feature_index(const std::string& name);  // -1 if unknown

struct CellFeatures {
  int rows = 0, cols = 0, features = 0;
  std::vector<float> values;  // rows x cols x features, row-major
  size_t dropped_points = 0;
  float at(int row, int col, int feature) const {
    return values[(size_t(row) * size_t(cols) + size_t(col)) * size_t(features) + size_t(feature)];
  }
};

CellFeatures compute_cell_features_cpu(const io::PointCloud& cloud, const GridSpec& grid);

// Push constants shared by the binning shaders.
struct BinPush {
  uint32_t points;
  uint32_t cells_per_side;
  float half_extent;
  float inv_cell;
};
static_assert(sizeof(BinPush) == 16);
struct CellFeaturePush {
  uint32_t cells_per_side;
  float half_extent;
  float cell_m;
  float ridge;
};
static_assert(sizeof(CellFeaturePush) == 16);
struct NeighbourhoodPush {
  uint32_t cells_per_side;
  int32_t ground_r;  // GridSpec::ground_window_cells()
  uint32_t pad0, pad1;
};
static_assert(sizeof(NeighbourhoodPush) == 16);

// The reusable onboard pass: buffers and pipelines are made once for up to max_points points;
// per scan: upload(), record() into a command list (or run()), then read features() on the
// device or download().
class CellFeaturePass {
 public:
  CellFeaturePass(Context& ctx, const GridSpec& grid, size_t max_points);
  // Copies the points into the device buffer (throws if more than max_points).
  void upload(std::span<const io::Point> points);
  // Appends the binning and feature dispatches (with their own timing regions).
  void record(CommandList& list);
  // upload + record + submit + wait with a list owned by the pass.
  void run(std::span<const io::Point> points, Profiler* profiler = nullptr);
  Buffer<float>& features() { return features_; }
  CellFeatures download() const;
  const GridSpec& grid() const { return grid_; }
  size_t max_points() const { return max_points_; }

 private:
  Context& ctx_;
  GridSpec grid_;
  size_t max_points_;
  uint32_t n_ = 0, cells_;
  uint32_t points_ = 0;
  Buffer<io::Point> points_buf_;
  Buffer<uint32_t> rank_;  // per binned point: its rank in its cell (from the counting atomic)
  Buffer<uint32_t> counts_, offsets_;
  Buffer<io::Point> sorted_;
  Buffer<float> features_;
  Buffer<float> ext_;  // per cell min z, mean, mean, max z (+inf, +inf, -inf, -inf when empty)
  Kernel count_k_, scan_k_, scatter_k_, features_k_, step_k_;
  CommandList list_;
  bool list_recorded_ = false;
};

CellFeatures compute_cell_features_vulkan(Context& ctx, const io::PointCloud& cloud, const GridSpec& grid,
                                          Profiler* profiler = nullptr);

}  // namespace vkt::grid
