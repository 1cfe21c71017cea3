#include "host/grid/cell_features.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vkt::grid {
namespace {

// Features 0..4 of one cell from its points, in the order given. shaders/cell_features.comp
// performs the same float operations (-ffp-contract=off here, `precise` there).
// Also the cell's min and max z (+inf and -inf for an empty cell).
void features_of_cell(std::span<const io::Point> pts, float cx, float cy, float ridge, float* out, float* zlo,
                      float* zhi) {
  const size_t n = pts.size();
  for (int k = 0; k < kCellFeatureCount; ++k) out[k] = 0.0f;
  *zlo = std::numeric_limits<float>::infinity();
  *zhi = -std::numeric_limits<float>::infinity();
  if (n == 0) return;
  // Pass 1: extremes and sums of x, y, z shifted by the cell centre and the first point's z
  // (shifts keep the float sums small; which point comes first does not change the result
  // beyond rounding).
  const float zref = pts[0].z;
  float zmin = zref, zmax = zref, sx = 0, sy = 0, sz = 0;
  for (const auto& p : pts) {
    zmin = std::min(zmin, p.z);
    zmax = std::max(zmax, p.z);
    sx += p.x - cx;
    sy += p.y - cy;
    sz += p.z - zref;
  }
  const float inv_n = 1.0f / float(n);
  const float mx = sx * inv_n, my = sy * inv_n, mz = sz * inv_n;
  // Pass 2: centred second moments.
  float szz = 0, sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (const auto& p : pts) {
    const float dz = (p.z - zref) - mz, dx = (p.x - cx) - mx, dy = (p.y - cy) - my;
    szz += dz * dz;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
    sxz += dx * dz;
    syz += dy * dz;
  }
  // Ridge plane fit dz = a dx + b dy and its residual sum of squares in closed form.
  const float lambda = float(n) * ridge;
  const float A = sxx + lambda, C = syy + lambda;
  const float det = A * C - sxy * sxy;
  const float a = (C * sxz - sxy * syz) / det, b = (A * syz - sxy * sxz) / det;
  const float fit = a * (a * sxx + b * sxy) + b * (a * sxy + b * syy);
  const float ssr = std::max(0.0f, szz - 2.0f * (a * sxz + b * syz) + fit);
  out[kCount] = float(n);
  out[kMeanHeight] = zref + mz;
  out[kHeightStd] = std::sqrt(szz * inv_n);
  out[kHeightRange] = zmax - zmin;
  out[kHeightDisturbance] = std::sqrt(ssr * inv_n);
  *zlo = zmin;
  *zhi = zmax;
}

// Features 5 (from features 0 and 1 of the 8-neighbours) and 6 (from the min/max z of the
// cells in the window; the window minimum taken separably, rows then columns) as
// shaders/cell_features_step.comp computes them.
void add_neighbourhood(CellFeatures& f, const std::vector<float>& zlo, const std::vector<float>& zhi, int R) {
  const int n = f.rows, F = f.features;
  // Lowest min z over columns c-R..c+R of each row, then over rows r-R..r+R of that.
  std::vector<float> across(zlo.size());
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      float m = std::numeric_limits<float>::infinity();
      for (int cc = std::max(0, c - R); cc <= std::min(n - 1, c + R); ++cc) m = std::min(m, zlo[size_t(r) * n + cc]);
      across[size_t(r) * n + c] = m;
    }
  }
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      float* cell = &f.values[(size_t(r) * n + c) * F];
      if (cell[kCount] == 0.0f) continue;
      float step = 0.0f;
      for (int dr = -1; dr <= 1; ++dr) {
        for (int dc = -1; dc <= 1; ++dc) {
          int rr = r + dr, cc = c + dc;
          if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= n || cc >= n) continue;
          const float* nb = &f.values[(size_t(rr) * n + cc) * F];
          if (nb[kCount] == 0.0f) continue;
          step = std::max(step, std::abs(nb[kMeanHeight] - cell[kMeanHeight]));
        }
      }
      cell[kMaxStep] = step;
      float ground = std::numeric_limits<float>::infinity();
      for (int rr = std::max(0, r - R); rr <= std::min(n - 1, r + R); ++rr) ground = std::min(ground, across[size_t(rr) * n + c]);
      cell[kHeightAboveGround] = zhi[size_t(r) * n + c] - ground;
    }
  }
}

constexpr uint32_t kInvalidCell = 0xffffffffu;

}  // namespace

std::vector<std::string> cell_feature_names() {
  return {"count", "mean_height", "height_std", "height_range", "height_disturbance", "max_step", "height_above_ground"};
}

int cell_feature_index(const std::string& name) {
  auto names = cell_feature_names();
  auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : int(it - names.begin());
}

CellFeatures compute_cell_features_cpu(const io::PointCloud& cloud, const GridSpec& grid) {
  grid.validate();
  const int n = grid.cells_per_side();
  const size_t cells = size_t(n) * size_t(n);
  CellFeatures f;
  f.rows = f.cols = n;
  f.features = kCellFeatureCount;
  f.values.assign(cells * kCellFeatureCount, 0.0f);
  // Counting sort by cell, keeping the input order inside each cell.
  std::vector<uint32_t> cell_of(cloud.size());
  std::vector<uint32_t> start(cells + 1, 0);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud[i];
    int64_t c = std::isfinite(p.z) ? cell_index(grid, p.x, p.y) : -1;
    cell_of[i] = c < 0 ? kInvalidCell : uint32_t(c);
    if (c < 0) ++f.dropped_points;
    else ++start[size_t(c) + 1];
  }
  for (size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
  std::vector<io::Point> sorted(cloud.size() - f.dropped_points);
  std::vector<uint32_t> cursor(start.begin(), start.end() - 1);
  for (size_t i = 0; i < cloud.size(); ++i) {
    if (cell_of[i] != kInvalidCell) sorted[cursor[cell_of[i]]++] = cloud[i];
  }
  std::vector<float> zlo(cells), zhi(cells);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      size_t cell = size_t(r) * n + c;
      std::span<const io::Point> pts(sorted.data() + start[cell], start[cell + 1] - start[cell]);
      features_of_cell(pts, grid.cell_center_x(r), grid.cell_center_y(c), kDisturbanceRidge,
                       &f.values[cell * kCellFeatureCount], &zlo[cell], &zhi[cell]);
    }
  }
  add_neighbourhood(f, zlo, zhi, grid.ground_window_cells());
  return f;
}

// ---- Vulkan ------------------------------------------------------------------------------

CellFeaturePass::CellFeaturePass(Context& ctx, const GridSpec& grid, size_t max_points)
    : ctx_(ctx),
      grid_((grid.validate(), grid)),
      max_points_(max_points),
      n_(uint32_t(grid.cells_per_side())),
      cells_(n_ * n_),
      points_buf_(ctx, max_points),
      rank_(ctx, max_points),
      counts_(ctx, cells_),
      offsets_(ctx, size_t(cells_) + 1),
      sorted_(ctx, max_points),
      features_(ctx, size_t(cells_) * kCellFeatureCount),
      ext_(ctx, size_t(cells_) * 4),
      count_k_(ctx, "bin_points_count", {256, 1, 1}),
      scan_k_(ctx, "bin_points_scan", {256, 1, 1}),
      scatter_k_(ctx, "bin_points_scatter", {256, 1, 1}),
      features_k_(ctx, "cell_features", {64, 1, 1}),
      step_k_(ctx, "cell_features_step", {8, 8, 1}),
      list_(ctx) {
  if (max_points >= 0xffffffffull) throw std::invalid_argument("CellFeaturePass: too many points");
  counts_.fill_bytes(0);  // from here on bin_points_scan leaves the counts zero after every scan
}

void CellFeaturePass::upload(std::span<const io::Point> points) {
  if (points.size() > max_points_) {
    throw std::invalid_argument("CellFeaturePass: " + std::to_string(points.size()) + " points exceed the " +
                                std::to_string(max_points_) + " it was made for");
  }
  points_ = uint32_t(points.size());
  points_buf_.upload(points);
  list_recorded_ = false;  // the point count is baked into the recorded push constants
}

void CellFeaturePass::record(CommandList& list) {
  const BinPush bin{points_, n_, grid_.half_extent(), grid_.inv_cell()};
  const CellFeaturePush feat{n_, grid_.half_extent(), grid_.cell_m, kDisturbanceRidge};
  list.begin_region("clear");
  list.fill(features_, 0u);           // empty cells keep these zeros
  list.concurrent();
  list.fill(ext_, 0x7f800000u);       // +inf: empty
  list.end_region();
  list.begin_region("bin_points_count");
  list.dispatch(count_k_, {&points_buf_, &rank_, &counts_}, bin, {std::max(points_, 1u)});
  list.end_region();
  list.begin_region("bin_points_scan");
  list.dispatch_groups(scan_k_, {&counts_, &offsets_}, bin, {1, 1, 1});
  list.end_region();
  list.begin_region("bin_points_scatter");
  list.dispatch(scatter_k_, {&points_buf_, &rank_, &offsets_, &sorted_}, bin, {std::max(points_, 1u)});
  list.end_region();
  list.begin_region("cell_features");
  list.dispatch(features_k_, {&sorted_, &offsets_, &features_, &ext_}, feat, {n_, n_});
  list.end_region();
  list.begin_region("cell_features_step");
  const NeighbourhoodPush nb{n_, grid_.ground_window_cells(), 0, 0};
  list.dispatch(step_k_, {&features_, &ext_}, nb, {n_, n_});
  list.end_region();
}

void CellFeaturePass::run(std::span<const io::Point> points, Profiler* profiler) {
  upload(points);
  if (!list_recorded_) {
    list_.begin();
    record(list_);
    list_.end();
    list_recorded_ = true;
  }
  list_.run(profiler);
}

CellFeatures CellFeaturePass::download() const {
  CellFeatures f;
  f.rows = f.cols = int(n_);
  f.features = kCellFeatureCount;
  f.values = features_.download();
  size_t binned = 0;
  for (size_t c = 0; c < f.values.size(); c += kCellFeatureCount) binned += size_t(f.values[c]);
  f.dropped_points = points_ - binned;
  return f;
}

CellFeatures compute_cell_features_vulkan(Context& ctx, const io::PointCloud& cloud, const GridSpec& grid,
                                          Profiler* profiler) {
  CellFeaturePass pass(ctx, grid, cloud.size());
  pass.run(cloud, profiler);
  return pass.download();
}

}  // namespace vkt::grid
