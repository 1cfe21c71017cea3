// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/point_labels.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vkt::mrf {
namespace {

constexpr int32_t kNoPoint = INT32_MAX;  // a cell's Zmin before any point

int32_t to_z_units(float m) { return int32_t(std::llround(double(m) * 1048576.0)); }

// The cell and quantised z of a point as bin_point computes them (cell_features.cpp); false
// for a point outside the grid or its vertical extent. Mirrored by shaders/point_labels.glsl.
bool point_cell(const grid::GridSpec& g, const io::Point& p, int64_t* cell, int32_t* z) {
  *cell = grid::cell_index(g, p.x, p.y);
  if (*cell < 0 || !std::isfinite(p.z) || !(std::abs(p.z) < 2048.0f)) return false;
  *z = int32_t(std::nearbyint(p.z * 1048576.0f));  // round half to even, as roundEven
  return true;
}

bool finite_point(const io::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

// Zmin differences above this (16 m) are clamped before the surface mean, so that the sum of up
// to 81 of them fits 32 bits on the GPU; no real window of ground cells spans 16 m.
constexpr uint32_t kMaxSurfaceDiff = 1u << 24;

struct CellGround {
  int32_t level = kNoPoint;  // the level the cell's points are measured from
  bool reference = false;    // a ground level from road/rough cells (else level = own Zmin)
};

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

std::vector<CellGround> ground_levels(std::span<const int32_t> zmin,
                                      std::span<const uint8_t> labels, int n,
                                      const PointLabelBands& b) {
  std::vector<CellGround> g(zmin.size());
  for (int row = 0; row < n; ++row)
    for (int col = 0; col < n; ++col)
      g[size_t(row) * n + col] = cell_ground(zmin, labels, n, row, col, b);
  return g;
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

void point_labels_cpu(std::span<const io::Point> points, std::span<const uint8_t> cell_labels,
                      const grid::GridSpec& grid, const PointLabelOptions& options,
                      PointLabelOutput& out) {
  const PointLabelBands b = point_label_bands(options);
  const int n = grid.cells_per_side();
  if (cell_labels.size() != size_t(n) * n)
    throw std::invalid_argument("point labels: " + std::to_string(cell_labels.size()) +
                                " cell labels for a grid of " + std::to_string(size_t(n) * n));
  std::vector<int32_t> zmin(cell_labels.size(), kNoPoint);
  int64_t cell;
  int32_t z;
  for (const io::Point& p : points)
    if (point_cell(grid, p, &cell, &z)) zmin[size_t(cell)] = std::min(zmin[size_t(cell)], z);
  const std::vector<CellGround> g = ground_levels(zmin, cell_labels, n, b);
  out.labels.resize(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const io::Point& p = points[i];
    if (!finite_point(p))
      out.labels[i] = kPointInvalid;
    else if (!point_cell(grid, p, &cell, &z))
      out.labels[i] = kPointOutside;
    else
      out.labels[i] = label_point(z, cell_labels[size_t(cell)] & 3u, g[size_t(cell)], b);
  }
  out.ground_height.resize(g.size());
  for (size_t k = 0; k < g.size(); ++k)
    out.ground_height[k] = g[k].reference ? float(double(g[k].level) / 1048576.0) : NAN;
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
  list.dispatch(min_k_, {&points_buf_, &cell_min_}, push, {std::max(points_, 1u)});
  list.dispatch(ground_k_, {&cell_min_, &cell_labels, &ground_}, push, {n_, n_});
  list.dispatch(label_k_, {&points_buf_, &cell_labels, &ground_, &packed_}, push,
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
