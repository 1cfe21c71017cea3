// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/point_labels.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "host/common/worker_pool.h"

namespace vkt::mrf {
namespace {

constexpr int32_t kNoPoint = INT32_MAX;  // a cell's Zmin before any point

int32_t to_z_units(float m) { return int32_t(std::llround(double(m) * 1048576.0)); }

// The cell and quantised z of a point as bin_point computes them (cell_features.cpp); false
// for a point outside the grid or its vertical extent. Mirrored by shaders/point_labels.glsl.
// The grid's constants are taken once per scan (grid::CellIndexer): grid::cell_index derives
// them per call (a double division and two lround calls a point, most of this step's time).
struct CellBinner : grid::CellIndexer {
  using grid::CellIndexer::CellIndexer;
  int64_t cell_index(float x, float y) const { return index(x, y); }

  bool point_cell(const io::Point& p, int64_t* cell, int32_t* z) const {
    *cell = cell_index(p.x, p.y);
    if (*cell < 0 || !std::isfinite(p.z) || !(std::abs(p.z) < 2048.0f)) return false;
    *z = int32_t(std::nearbyint(p.z * 1048576.0f));  // round half to even, as roundEven
    return true;
  }
};

bool finite_point(const io::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Zmin differences above this (16 m) are clamped before the surface mean, so that the sum of up
// to 81 of them fits 32 bits on the GPU; no real window of ground cells spans 16 m.
constexpr uint32_t kMaxSurfaceDiff = 1u << 24;

using CellGround = PointGroundLevel;

bool ground_cell(std::span<const int32_t> zmin, std::span<const uint8_t> labels, size_t k) {
  return (labels[k] & 3u) <= 1 && zmin[k] != kNoPoint;
}

// The lowest Zmin of the ground cells of the (2r+1)^2 window, kNoPoint when it has none.
int32_t window_min(std::span<const int32_t> zmin, std::span<const uint8_t> labels, int n, int row,
                   int col, int r) {
  int32_t m = kNoPoint;
  for (int i = std::max(0, row - r); i <= std::min(n - 1, row + r); ++i)
    for (int j = std::max(0, col - r); j <= std::min(n - 1, col + r); ++j)
      if (ground_cell(zmin, labels, size_t(i) * n + j)) m = std::min(m, zmin[size_t(i) * n + j]);
  return m;
}

// The local ground surface S: the mean Zmin of the ground cells of the (2R+1)^2 window (floor,
// as lowest + mean difference), kNoPoint when it has none. A mean, not the lowest: on a slope
// the window's lowest cell lies below the centre, its mean does not.
int32_t surface_mean(std::span<const int32_t> zmin, std::span<const uint8_t> labels, int n, int row,
                     int col, int R) {
  const int32_t low = window_min(zmin, labels, n, row, col, R);
  if (low == kNoPoint) return kNoPoint;
  uint32_t sum = 0, count = 0;
  for (int i = std::max(0, row - R); i <= std::min(n - 1, row + R); ++i)
    for (int j = std::max(0, col - R); j <= std::min(n - 1, col + R); ++j) {
      const size_t k = size_t(i) * n + j;
      if (!ground_cell(zmin, labels, k)) continue;
      sum += std::min(uint32_t(int64_t(zmin[k]) - low), kMaxSurfaceDiff);
      ++count;
    }
  return int32_t(int64_t(low) + sum / count);
}

// Road/rough cell: G = the window's lowest ground Zmin (r), or its own when lower. Obstacle or
// unknown cell with a surface S (R): its own Zmin when that lies at most `tolerance` above S
// (the foot of a car or a wall: its lowest return is the ground), else S. No surface: own Zmin,
// no reference.
CellGround cell_ground(std::span<const int32_t> zmin, std::span<const uint8_t> labels, int n,
                       int row, int col, const PointLabelBands& b) {
  const size_t c = size_t(row) * n + col;
  if ((labels[c] & 3u) <= 1) {
    const int32_t g = std::min(window_min(zmin, labels, n, row, col, b.window), zmin[c]);
    return {g, g != kNoPoint};
  }
  const int32_t s = surface_mean(zmin, labels, n, row, col, b.surface);
  if (s == kNoPoint) return {zmin[c], false};
  return {int64_t(zmin[c]) - s <= b.tolerance ? zmin[c] : s, true};
}

// The direct definition: every cell's windows looped over (the shader does the same).
std::vector<CellGround> ground_levels_direct(std::span<const int32_t> zmin,
                                             std::span<const uint8_t> labels, int n,
                                             const PointLabelBands& b) {
  std::vector<CellGround> g(zmin.size());
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col)
      g[size_t(row) * n + col] = cell_ground(zmin, labels, n, row, col, b);
  return g;
}

// out[k] = op over the cells of k's row within w of k, clamped to the grid (the first pass of a
// separable (2w+1) x (2w+1) window).
template <typename T, typename Op>
void row_pass(const std::vector<T>& in, std::vector<T>& out, int n, int w, T init, Op op) {
  out.resize(in.size());
  for (int row = 0; row < n; ++row) {
    const T* line = in.data() + size_t(row) * n;
    for (int col = 0; col < n; ++col) {
      T v = init;
      for (int c = std::max(0, col - w); c <= std::min(n - 1, col + w); ++c) v = op(v, line[c]);
      out[size_t(row) * n + col] = v;
    }
  }
}

// The same along columns, a whole row at a time (contiguous, so the compiler vectorises it).
template <typename T, typename Op>
void column_pass(const std::vector<T>& in, std::vector<T>& out, int n, int w, T init, Op op) {
  out.assign(in.size(), init);
  for (int row = 0; row < n; ++row) {
    T* dst = out.data() + size_t(row) * n;
    for (int r = std::max(0, row - w); r <= std::min(n - 1, row + w); ++r) {
      const T* src = in.data() + size_t(r) * n;
      for (int col = 0; col < n; ++col) dst[col] = op(dst[col], src[col]);
    }
  }
}

// The (2w+1) x (2w+1) window fold of `in` into `out`, through `rows` (the pass along rows).
template <typename T, typename Op>
void window_fold(const std::vector<T>& in, std::vector<T>& rows, std::vector<T>& out, int n, int w,
                 T init, Op op) {
  row_pass(in, rows, n, w, init, op);
  column_pass(rows, out, n, w, init, op);
}

// The ground cells' Zmin (kNoPoint elsewhere; INT32_MIN elsewhere for the maximum), as int64
// for the sums (0 elsewhere) and their count.
void ground_z(std::span<const int32_t> zmin, std::span<const uint8_t> labels,
              PointLabelScratch& w) {
  const size_t cells = zmin.size();
  w.ground_z.resize(cells);
  w.ground_high.resize(cells);
  w.sum.resize(cells);
  w.count.resize(cells);
  for (size_t k = 0; k < cells; ++k) {
    const bool ground = ground_cell(zmin, labels, k);
    w.ground_z[k] = ground ? zmin[k] : kNoPoint;
    w.ground_high[k] = ground ? zmin[k] : INT32_MIN;
    w.sum[k] = ground ? zmin[k] : 0;
    w.count[k] = ground;
  }
}

// The same levels as ground_levels_direct, by separable window passes (a 5 x 5 window is two
// passes of 5 cells, not 25 + 25 per cell). The surface mean is lowest + floor(sum of clamped
// differences / count); where no difference reaches the clamp (the window's highest ground Zmin
// at most kMaxSurfaceDiff above its lowest) that sum is the window's sum - count * lowest, exact
// in int64; the rare windows that reach it are summed directly.
void ground_levels(std::span<const int32_t> zmin, std::span<const uint8_t> labels, int n,
                   const PointLabelBands& b, PointLabelScratch& w, std::vector<CellGround>& g) {
  ground_z(zmin, labels, w);
  auto lower = [](int32_t x, int32_t y) { return std::min(x, y); };
  auto higher = [](int32_t x, int32_t y) { return std::max(x, y); };
  window_fold(w.ground_z, w.pass32, w.low_r, n, b.window, kNoPoint, lower);
  window_fold(w.ground_z, w.pass32, w.low_s, n, b.surface, kNoPoint, lower);
  window_fold(w.ground_high, w.pass32, w.high_s, n, b.surface, INT32_MIN, higher);
  window_fold(w.sum, w.pass64, w.sum_s, n, b.surface, int64_t(0), std::plus<int64_t>());
  window_fold(w.count, w.pass32, w.count_s, n, b.surface, int32_t(0), std::plus<int32_t>());
  g.resize(zmin.size());
  for (size_t c = 0; c < g.size(); ++c) {
    if ((labels[c] & 3u) <= 1) {
      const int32_t level = std::min(w.low_r[c], zmin[c]);
      g[c] = {level, level != kNoPoint};
      continue;
    }
    const int32_t low = w.low_s[c];
    if (low == kNoPoint) {
      g[c] = {zmin[c], false};
      continue;
    }
    const int32_t s =
        int64_t(w.high_s[c]) - low <= int64_t(kMaxSurfaceDiff)
            ? int32_t(low + (w.sum_s[c] - int64_t(w.count_s[c]) * low) / w.count_s[c])
            : surface_mean(zmin, labels, n, int(c / size_t(n)), int(c % size_t(n)), b.surface);
    g[c] = {int64_t(zmin[c]) - s <= b.tolerance ? zmin[c] : s, true};
  }
}

uint8_t label_point(int32_t z, uint8_t cell_label, const CellGround& g, const PointLabelBands& b) {
  const int64_t h = int64_t(z) - int64_t(g.level);
  if (h > b.overhead) return kPointOverhead;
  if (cell_label <= 1) return h <= b.ground ? cell_label : kPointObstacle;
  return g.reference && h <= b.foot ? kPointRough : kPointObstacle;
}

}  // namespace

void PointLabelOptions::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("point labels: " + what); };
  if (ground_window_cells < 0 || ground_window_cells > grid::GridSpec::kMaxGroundWindowCells)
    bad("ground window " + std::to_string(ground_window_cells) + " cells is outside 0..24");
  if (surface_window_cells < 0 || surface_window_cells > kMaxSurfaceWindowCells)
    bad("surface window " + std::to_string(surface_window_cells) + " cells is outside 0..4");
  for (float v : {ground_band_m, foot_band_m, overhead_m, foot_tolerance_m})
    if (!(std::isfinite(v) && v >= 0.0f && v <= 1000.0f))
      bad("height " + std::to_string(v) + " m is not in 0..1000");
}

PointLabelBands point_label_bands(const PointLabelOptions& o) {
  o.validate();
  return {o.ground_window_cells,    to_z_units(o.ground_band_m), to_z_units(o.foot_band_m),
          to_z_units(o.overhead_m), o.surface_window_cells,      to_z_units(o.foot_tolerance_m)};
}

namespace {

// Runs job(part, first, last) over `parts` contiguous ranges of [0, n): on the pool when there
// is one, else as one part on this thread.
template <typename Job>
void over_parts(WorkerPool* pool, size_t n, Job&& job) {
  const int parts = pool ? pool->size() : 1;
  auto part = [&](int t) {
    const auto [first, last] = WorkerPool::split(int(n), t, parts);
    job(t, size_t(first), size_t(last));
  };
  if (pool && parts > 1)
    pool->run(part);
  else
    part(0);
}

constexpr int32_t kInvalidCell = -1, kOutsideCell = -2;  // point_cell of such points

// Per point its cell (or kInvalidCell / kOutsideCell) and quantised z, and per cell the lowest
// z. Split by point ranges: each part keeps its own lowest z per cell, then merged
// (a minimum does not depend on the order or the split, so any number of parts gives the same
// Zmin).
void bin_points(std::span<const io::Point> points, const CellBinner& bin, size_t cells,
                WorkerPool* pool, PointLabelScratch& w) {
  const int parts = pool ? pool->size() : 1;
  w.point_cell.resize(points.size());
  w.point_z.resize(points.size());
  w.zmin.resize(cells);
  if (parts > 1) w.part_zmin.resize(size_t(parts) * cells);
  over_parts(pool, points.size(), [&](int t, size_t first, size_t last) {
    int32_t* zmin = parts > 1 ? w.part_zmin.data() + size_t(t) * cells : w.zmin.data();
    std::fill(zmin, zmin + cells, kNoPoint);
    int64_t cell;
    int32_t z;
    for (size_t i = first; i < last; ++i) {
      const io::Point& p = points[i];
      if (!finite_point(p)) {
        w.point_cell[i] = kInvalidCell;
      } else if (!bin.point_cell(p, &cell, &z)) {
        w.point_cell[i] = kOutsideCell;
      } else {
        w.point_cell[i] = int32_t(cell);
        w.point_z[i] = z;
        zmin[size_t(cell)] = std::min(zmin[size_t(cell)], z);
      }
    }
  });
  if (parts == 1) return;
  // On this thread: a pool job of its own cost more than the merge (a wake-up on a loaded core).
  std::copy_n(w.part_zmin.data(), cells, w.zmin.data());
  for (int t = 1; t < parts; ++t) {
    const int32_t* part = w.part_zmin.data() + size_t(t) * cells;
    for (size_t k = 0; k < cells; ++k) w.zmin[k] = std::min(w.zmin[k], part[k]);
  }
}

void label_points_cpu(std::span<const io::Point> points, std::span<const uint8_t> cell_labels,
                      const grid::GridSpec& grid, const PointLabelOptions& options, bool separable,
                      WorkerPool* pool, PointLabelOutput& out) {
  const PointLabelBands b = point_label_bands(options);
  const CellBinner bin(grid);
  const int n = bin.n;
  if (cell_labels.size() != size_t(n) * n)
    throw std::invalid_argument("point labels: " + std::to_string(cell_labels.size()) +
                                " cell labels for a grid of " + std::to_string(size_t(n) * n));
  PointLabelScratch& w = out.scratch;
  bin_points(points, bin, cell_labels.size(), pool, w);
  std::vector<CellGround> direct;
  if (separable)
    ground_levels(w.zmin, cell_labels, n, b, w, w.levels);
  else
    direct = ground_levels_direct(w.zmin, cell_labels, n, b);
  const std::vector<CellGround>& g = separable ? w.levels : direct;
  out.labels.resize(points.size());
  over_parts(pool, points.size(), [&](int, size_t first, size_t last) {
    for (size_t i = first; i < last; ++i) {
      const int32_t cell = w.point_cell[i];
      out.labels[i] =
          cell == kInvalidCell ? kPointInvalid
          : cell == kOutsideCell
              ? kPointOutside
              : label_point(w.point_z[i], cell_labels[size_t(cell)] & 3u, g[size_t(cell)], b);
    }
  });
  out.ground_height.resize(g.size());
  for (size_t k = 0; k < g.size(); ++k)
    out.ground_height[k] = g[k].reference ? float(double(g[k].level) / 1048576.0) : NAN;
}

}  // namespace

void point_labels_cpu(std::span<const io::Point> points, std::span<const uint8_t> cell_labels,
                      const grid::GridSpec& grid, const PointLabelOptions& options,
                      PointLabelOutput& out, WorkerPool* pool) {
  label_points_cpu(points, cell_labels, grid, options, true, pool, out);
}

void point_labels_cpu_direct(std::span<const io::Point> points,
                             std::span<const uint8_t> cell_labels, const grid::GridSpec& grid,
                             const PointLabelOptions& options, PointLabelOutput& out) {
  label_points_cpu(points, cell_labels, grid, options, false, nullptr, out);
}

namespace {
struct PointLabelPush {
  uint32_t points, cells_per_side;
  float half_extent, inv_cell;
  int32_t window, ground, foot, overhead, surface, tolerance;
};
}  // namespace

PointLabelPass::PointLabelPass(Context& ctx, const grid::GridSpec& grid,
                               const PointLabelOptions& options, size_t max_points)
    : grid_(grid),
      bands_(point_label_bands(options)),
      max_points_(max_points),
      n_(uint32_t(grid.cells_per_side())),
      points_buf_(ctx, max_points),
      cell_min_(ctx, size_t(n_) * n_),
      ground_(ctx, size_t(n_) * n_ * 2),
      packed_(ctx, (max_points + 3) / 4),
      min_k_(ctx, "point_labels_min", {64, 1, 1}),
      ground_k_(ctx, "point_labels_ground", {8, 8, 1}),
      label_k_(ctx, "point_labels", {64, 1, 1}) {
  grid_.validate();
  packed_host_.resize(packed_.size());
  ground_host_.resize(ground_.size());
}

void PointLabelPass::upload(std::span<const io::Point> points) {
  if (points.size() > max_points_)
    throw std::invalid_argument("PointLabelPass: " + std::to_string(points.size()) +
                                " points exceed the " + std::to_string(max_points_) +
                                " it was made for");
  points_ = uint32_t(points.size());
  points_buf_.upload(points);
  source_ = &points_buf_;
}

void PointLabelPass::use_points(const Buffer<io::Point>& points, size_t count) {
  if (count > max_points_ || count > points.size())
    throw std::invalid_argument("PointLabelPass: " + std::to_string(count) +
                                " points exceed the pass's " + std::to_string(max_points_) +
                                " or the buffer's " + std::to_string(points.size()));
  points_ = uint32_t(count);
  source_ = &points;
}

void PointLabelPass::record(CommandList& list, const Buffer<uint32_t>& cell_labels) {
  if (cell_labels.size() < size_t(n_) * n_)
    throw std::invalid_argument("PointLabelPass: cell labels smaller than the grid");
  const PointLabelPush push{
      points_,       n_,          grid_.half_extent(), grid_.inv_cell(), bands_.window,
      bands_.ground, bands_.foot, bands_.overhead,     bands_.surface,   bands_.tolerance};
  list.fill(cell_min_, uint32_t(kNoPoint));
  list.barrier();
  list.begin_region("point_labels");
  list.dispatch(min_k_, {source_, &cell_min_}, push, {std::max(points_, 1u)});
  list.dispatch(ground_k_, {&cell_min_, &cell_labels, &ground_}, push, {n_, n_});
  list.dispatch(label_k_, {source_, &cell_labels, &ground_, &packed_}, push,
                {std::max((points_ + 3) / 4, 1u)});
  list.end_region();
}

void PointLabelPass::download(PointLabelOutput& out) {
  const size_t words = (size_t(points_) + 3) / 4;
  packed_.download(std::span<uint32_t>(packed_host_.data(), words));
  out.labels.resize(points_);
  for (size_t i = 0; i < points_; ++i)
    out.labels[i] = uint8_t(packed_host_[i / 4] >> (8 * (i % 4)));
  ground_.download(std::span<int32_t>(ground_host_));
  out.ground_height.resize(size_t(n_) * n_);
  for (size_t k = 0; k < out.ground_height.size(); ++k)
    out.ground_height[k] =
        ground_host_[2 * k + 1] ? float(double(ground_host_[2 * k]) / 1048576.0) : NAN;
}

void point_labels_vulkan(Context& ctx, std::span<const io::Point> points,
                         std::span<const uint8_t> cell_labels, const grid::GridSpec& grid,
                         const PointLabelOptions& options, PointLabelOutput& out) {
  const size_t cells = size_t(grid.cells_per_side()) * grid.cells_per_side();
  if (cell_labels.size() != cells)
    throw std::invalid_argument("point labels: " + std::to_string(cell_labels.size()) +
                                " cell labels for a grid of " + std::to_string(cells));
  std::vector<uint32_t> wide(cell_labels.begin(), cell_labels.end());
  Buffer<uint32_t> labels(ctx, std::span<const uint32_t>(wide));
  PointLabelPass pass(ctx, grid, options, std::max<size_t>(points.size(), 1));
  pass.upload(points);
  CommandList list(ctx);
  list.begin();
  pass.record(list, labels);
  list.end();
  list.run();
  pass.download(out);
}

}  // namespace vkt::mrf
