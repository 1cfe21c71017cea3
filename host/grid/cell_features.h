// SPDX-License-Identifier: Apache-2.0
// Cell features of pipeline A (000 Sec. III): points are binned into the sensor-centred grid
// (grid_spec.h for the orientation) and every cell gets kCellFeatureCount features, count first,
// the rows of cell_feature_table.h (names, minimum counts, what each one is).
// Overhead cut (GridSpec::height_cap_m): points more than that above their cell's lowest point
// are left out of the cell's features, count included (the lowest point always stays).
// Points outside the grid, with NaN/Inf x, y, z or with |z| >= 2048 m (kMaxAbsZ: the grid's
// vertical extent) are dropped and counted (dropped_points).
//
// EXACT MOMENTS (the definition both backends compute, bit for bit): every binned point is
// quantised (bin_point) to U, V = floor(65536 * its position inside the cell along rows and
// columns), i.e. 1/65536 of a cell (7.6 um at 0.5 m), and Z = round-half-even(z * 2^20), i.e.
// 2^-20 m (0.95 um); per cell the integer sums n, sum U, V, Z, U^2, V^2, UV, UZ, VZ, Z^2 are
// exact (CellMoments), so they do not depend on the order of the points. Features 1, 2 and 4
// are evaluated from them in double (features_from_moments: centred sums S = sum - sum*sum/n,
// then the closed-form ridge plane fit), height_range and the window minimum from the exact
// float min and max z. Against a double-precision two-pass evaluation of cell_feature_table.h's
// formulas on the unquantised points the differences are below 1e-5 relative + 1e-6 m, except
// height_disturbance of rough cells (x, y quantisation times a steep fitted slope: up to
// 1.6e-5 relative seen; test CellFeatures.MomentsMatchTheFloatDefinitions allows 3e-5).
//
// GPU (no float atomics), one recorded list of six dispatches, no fills (Int64; Int32Pairs has
// seven, see below):
// bin_points_count (per point its cell and a 32-bit integer atomic count per cell whose
// return value is the point's rank) -> bin_points_scan (exclusive prefix sum of the counts,
// each rounded up to 4; clears the counts) -> bin_points_scatter (the point quantised and
// packed in 64 bits to its cell's slot) -> cell_features (2-D, every cell: exact integer sums over
// its points, 4 per 32-byte load, then features 0..4; per cell min Z, max Z, mean) ->
// cell_features_rowmin -> cell_features_step (2-D, every cell: features 5, 6 and 7, the window
// minimum separably, the neighbours' min Z as an exact 64-bit sum). No 64-bit atomics.
// Two variants (MomentPath): Int64 with shaderInt64 and shaderFloat64
// (DeviceInfo::int64_float64), and Int32Pairs for devices without them: the scan also lists the
// occupied cells (cell_features_bin_scan_i32), cell_features_bin_scatter_i32, then
// cell_features_i32_clear (the empty cells' values, every cell) and, by indirect dispatch over
// the occupied cells only, cell_features_i32 (the same sums in 32-bit word pairs with carries, the
// same double operations in shaders/soft_f64.glsl's correctly rounded binary64 on 32-bit
// integers) and cell_features_step_i32. Either way counts and features equal the CPU's bit for
// bit, whatever the point order.
#pragma once
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/grid/cell_feature_table.h"
#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "runtime/vkt.h"

namespace vkt {
class WorkerPool;  // host/common/worker_pool.h
}

namespace vkt::grid {

// height_above_local_ground: cells within this of the window's lowest min z are ground (m).
constexpr float kLocalGroundBand = 0.25f;
// Remission is quantised to R = round(kRemissionScale * clamp(r, 0, 1)) (8 bits: every sum of
// a scan of < 2^24 points fits 32 bits) and averaged as double(sum R) / n / kRemissionScale.
constexpr float kRemissionScale = 255.0f;
uint32_t quantise_remission(float r);
// Whether a scan carries remission: some point has a finite, nonzero intensity. A scan read
// without it (.npy N x 3, PCD without intensity) or whose values are all 0 or NaN has none.
bool has_remission(std::span<const io::Point> points);
// Ridge parameter of height_disturbance: lambda = n * kDisturbanceRidge (m^2).
constexpr float kDisturbanceRidge = 0.0025f;

struct CellFeatures {
  int rows = 0, cols = 0, features = 0;
  std::vector<float> values;  // rows x cols x features, row-major
  size_t dropped_points = 0;
  float at(int row, int col, int feature) const {
    return values[(size_t(row) * size_t(cols) + size_t(col)) * size_t(features) + size_t(feature)];
  }
};

// count_scale: per cell, the factor of count_ratio (host/sensors scan_frame.h
// count_scale_table); empty: count_ratio is NaN in every occupied cell (no known sensor).
CellFeatures compute_cell_features_cpu(std::span<const io::Point> points, const GridSpec& grid,
                                       std::span<const float> count_scale = {});

struct CellFeatureScratch;
// The same into `out` with the working buffers of `scratch`, both kept by the caller between
// scans: a warm caller (TerrainClassifier's CPU path) allocates and page-faults nothing per scan,
// and only the cells the last scan occupied are cleared (fresh 8 MB of moments and features a
// scan were a third of the CPU path's time: perf/results/real-terrain.md, "CPU path buffers").
// With a pool, the points and the rows are split over its threads: the same features bit for bit
// (tests/grid: CellFeaturesCpu.ThePartsOfAPoolGiveTheSameFeatures).
void compute_cell_features_cpu(std::span<const io::Point> points, const GridSpec& grid,
                               std::span<const float> count_scale, CellFeatureScratch& scratch,
                               CellFeatures& out, WorkerPool* pool = nullptr);

// The vertical extent of the grid: points with |z| >= kMaxAbsZ m are dropped (Z fits 32 bits).
constexpr float kMaxAbsZ = 2048.0f;

// One point's cell and quantised coordinates (EXACT MOMENTS above); false when it is dropped.
struct BinnedPoint {
  uint32_t cell;
  uint32_t u, v;  // 0 .. 65535
  int32_t z;      // z in units of 2^-20 m
  uint32_t r;     // quantised remission (quantise_remission)
};
bool bin_point(const GridSpec& grid, const io::Point& p, BinnedPoint* out);

// The exact integer moments of one cell (the sums the GPU pass accumulates with atomics).
struct CellMoments {
  uint64_t n = 0, su = 0, sv = 0;
  int64_t sz = 0;
  uint64_t suu = 0, svv = 0, suv = 0;
  __int128 suz = 0, svz = 0, szz = 0;
  int32_t z_min = 0x7fffffff, z_max = -0x7fffffff - 1;
  uint64_t sr = 0;  // sum of the quantised remission R
  void add(const BinnedPoint& p);
};
// The features that come from a cell's moments alone (0..4: count .. height_disturbance), into
// its row `out` of kCellFeatureCount values, which starts all 0 (an empty cell leaves it so);
// the neighbourhood features are add_neighbourhood's (cell_features.cpp).
void features_from_moments(const CellMoments& m, float cell_m, float ridge, float* out);
// compute_cell_features_cpu's working buffers (one set per caller; not shared between threads).
struct CellFeatureScratch {
  std::vector<CellMoments> moments;  // per cell; all but the `occupied` ones are as constructed
  std::vector<uint32_t> occupied;    // the cells with points: by part, in the order first binned
  std::vector<std::vector<uint32_t>> part_occupied;  // each part's, kept so that no scan allocates
  // The points kept, binned once (the height cap reads them twice): part_points[t * parts + d]
  // holds part t's points whose cells are in part d's rows, in input order; row_part: a row's part.
  std::vector<std::vector<BinnedPoint>> part_points;
  std::vector<uint16_t> row_part;
  std::vector<int32_t> lowest, zlo, zhi, across;
  std::vector<uint64_t> rsum;
};
// Feature remission_mean of an occupied cell (of a scan with remission) from its moments.
float remission_mean(const CellMoments& m);
// Feature range of cell (row, col): sqrt(ri^2 + ci^2) * cell_m / 2 in double, ri = n - 1 - 2 row,
// ci = n - 1 - 2 col (twice the centre's x and y in cells), rounded to float once.
float cell_range(const GridSpec& grid, int row, int col);

// Push constants of the shaders.
struct BinPush {
  uint32_t points;
  uint32_t cells_per_side;
  float half_extent;
  float inv_cell;
};
static_assert(sizeof(BinPush) == 16);
struct CellFeaturePush {
  uint32_t cells_per_side;
  int32_t ground_r;  // GridSpec::ground_window_cells()
  float cell_m;
  float ridge;
  uint32_t cap;        // GridSpec::height_cap_z() saturated to 2^32 - 1 (no cap)
  uint32_t remission;  // 1 when the scan has remission (has_remission), else 0
  uint32_t pad0, pad1;
};
static_assert(sizeof(CellFeaturePush) == 32);
struct NeighbourhoodPush {
  uint32_t cells_per_side;
  int32_t ground_r;
  uint32_t remission;  // as CellFeaturePush::remission
  uint32_t band_z;     // kLocalGroundBand in units of 2^-20 m
};
static_assert(sizeof(NeighbourhoodPush) == 16);
// cell_features_i32 (the int32-pair path's soft-double pass over the occupied cells).
struct SoftFeaturePush {
  uint32_t table_n;  // entries of the 1/n, n * ridge table
  uint32_t pad;
  uint32_t hx[2];      // double(cell_m) / 65536 as (low, high) words
  uint32_t ridge[2];   // double(kDisturbanceRidge)
  uint32_t cap;        // as CellFeaturePush
  uint32_t remission;  // as CellFeaturePush
};
static_assert(sizeof(SoftFeaturePush) == 32);

// Which variant of the 64-bit passes CellFeaturePass runs: Auto takes Int64 where the device
// has 64-bit integers and doubles (faster: perf/results/gpu-ready.md), else Int32Pairs.
enum class MomentPath { Auto, Int64, Int32Pairs };
MomentPath resolve_moment_path(MomentPath path, const DeviceInfo& info);

// The reusable onboard pass: buffers and pipelines are made once for up to max_points points;
// per scan: upload(), record() into a command list (or run()), then read features() on the
// device or download().
class CellFeaturePass {
 public:
  // Throws when max_points >= 2^24 (the exact 64-bit sums), or for MomentPath::Int64 on a
  // device without 64-bit integers or doubles.
  CellFeaturePass(Context& ctx, const GridSpec& grid, size_t max_points,
                  MomentPath path = MomentPath::Auto);
  MomentPath moment_path() const { return path_; }
  // Copies the points into the device buffer (throws if more than max_points), and the count
  // scale (one per cell, as compute_cell_features_cpu's; empty: NaN, uploaded once).
  void upload(std::span<const io::Point> points, std::span<const float> count_scale = {});
  // Appends the binning and feature dispatches (with their own timing regions).
  void record(CommandList& list);
  // upload + record + submit + wait with a list owned by the pass.
  void run(std::span<const io::Point> points, Profiler* profiler = nullptr,
           std::span<const float> count_scale = {});
  Buffer<float>& features() { return features_; }
  // The uploaded points, as upload() got them (the per-point label pass reads them too).
  const Buffer<io::Point>& points() const { return points_buf_; }
  CellFeatures download() const;
  const GridSpec& grid() const { return grid_; }
  size_t max_points() const { return max_points_; }

 private:
  Context& ctx_;
  GridSpec grid_;
  size_t max_points_;
  MomentPath path_;
  uint32_t n_ = 0, cells_;
  uint32_t points_ = 0, recorded_points_ = 0xffffffffu;
  bool remission_ = false, recorded_remission_ = false;  // has_remission() of the uploaded scan
  Buffer<io::Point> points_buf_;
  Buffer<uint32_t> rank_;  // per binned point: its rank in its cell (the counting atomic's value)
  Buffer<uint32_t> counts_, offsets_;  // per cell (padded to 4 cells): count; (first slot, count)
  Buffer<uint64_t> sorted_;            // packed points (U | V << 16) << 32 | Z in cell order
  Buffer<float> features_;
  Buffer<uint32_t> rem_;          // per slot of sorted_: the point's quantised remission
  Buffer<float> range_;           // per cell: its range (cell_range), uploaded once
  Buffer<float> count_scale_;     // per cell: count_ratio's factor, uploaded with each scan
  bool count_scale_nan_ = false;  // count_scale_ holds NaN (the last scan gave no table)
  Buffer<int32_t> ext_;           // per cell: min Z, max Z, mean height bits, sum of remission
  Buffer<int32_t> rowmin_;        // per cell: lowest min Z over the window's columns of its row
  // Int32Pairs only (a few words otherwise): the occupied cells in cell order and their count as
  // indirect dispatch counts (workgroups of 64, 1, 1, cells), both from cell_features_bin_scan_i32,
  // and the 1/n, n * ridge table of cell_features_i32.
  Buffer<uint32_t> occupied_, work_, ntable_;
  uint32_t table_n_ = 0;
  Kernel count_k_, scan_k_, scatter_k_, features_k_, rowmin_k_, step_k_;
  std::unique_ptr<Kernel> soft_k_;  // Int32Pairs: cell_features_i32
  CommandList list_;
  bool list_recorded_ = false;
};

CellFeatures compute_cell_features_vulkan(Context& ctx, const io::PointCloud& cloud,
                                          const GridSpec& grid, Profiler* profiler = nullptr,
                                          MomentPath path = MomentPath::Auto,
                                          std::span<const float> count_scale = {});

}  // namespace vkt::grid
