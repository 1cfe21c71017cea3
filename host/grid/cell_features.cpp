// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives, in dispatch order:
//   cell_features_bin_count    points -> atomic count per cell
//   cell_features_bin_scan     exclusive prefix sum of the counts (each cell's slot range)
//   cell_features_bin_scatter  points -> their cell's slots, quantised
//   cell_features              per-cell features 0..4 (count, mean, std, range, disturbance)
//   cell_features_rowmin       first, separable half of the height_above_ground window
//   cell_features_step         the neighbourhood features (max_step, height_above_ground, ...)
// Without shaderInt64/shaderFloat64 (MomentPath::Int32Pairs): cell_features_bin_scan_i32 (also
// lists the occupied cells), cell_features_bin_scatter_i32, cell_features_i32_clear (the empty
// cells' values), cell_features_i32 (over the listed cells, indirect dispatch: the exact sums
// as 32-bit word pairs, features 0..4 in soft double), cell_features_rowmin,
// cell_features_step_i32 (over the list). Each _i32 shader is built from its int64 pass's source
// with -DVKT_INT32_PAIRS (its `// vkt-shader-variant` line; cmake/Shaders.cmake).
#include "host/grid/cell_features.h"

#include "host/common/worker_pool.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace vkt::grid {
namespace {

// job(t) for each part of the pool, or job(0) alone without one.
template <class Job>
void for_parts(WorkerPool* pool, Job&& job) {
  if (pool)
    pool->run(job);
  else
    job(0);
}

constexpr double kTwo32 = 4294967296.0;

// hi * 2^32 + lo of an exact sum T, split as the shader's pair_value does: hi = floor(T / 2^32),
// lo = T mod 2^32.
double pair_value(__int128 t) {
  const int64_t hi = int64_t(t >> 32);
  const uint64_t lo = uint64_t(t) & 0xffffffffull;
  return double(hi) * kTwo32 + double(lo);
}

// Feature 9: the mean remission over the occupied cells of the 3 x 3 block (inside the grid);
// the sums are exact integers (< 2^32 for a scan of < 2^24 points), divided in double.
float block_remission(const CellFeatures& f, const std::vector<uint64_t>& rsum, int r, int c) {
  const int n = f.rows, F = f.features;
  uint64_t s = 0, cnt = 0;
  for (int rr = std::max(0, r - 1); rr <= std::min(n - 1, r + 1); ++rr) {
    for (int cc = std::max(0, c - 1); cc <= std::min(n - 1, c + 1); ++cc) {
      const size_t k = size_t(rr) * n + cc;
      s += rsum[k];
      cnt += uint64_t(f.values[k * F + kCount]);  // 0 for an empty cell
    }
  }
  return float(double(s) / double(cnt) * (1.0 / double(kRemissionScale)));
}

// Feature 11's ground level: the exact integer sum and count of the min Z of the occupied cells
// of the (2R+1) x (2R+1) window whose min Z is within the band of the window minimum `wmin`
// (the cell that gives wmin always counts).
struct LocalGround {
  int64_t sum = 0;
  int64_t count = 0;
};
LocalGround local_ground_z(const CellFeatures& f, const std::vector<int32_t>& zlo, int r, int c,
                           int R, int32_t wmin) {
  const int n = f.rows;
  const int64_t limit = int64_t(wmin) + int64_t(std::llround(double(kLocalGroundBand) * 1048576.0));
  LocalGround g;
  for (int rr = std::max(0, r - R); rr <= std::min(n - 1, r + R); ++rr) {
    for (int cc = std::max(0, c - R); cc <= std::min(n - 1, c + R); ++cc) {
      const int32_t z = zlo[size_t(rr) * n + cc];  // INT32_MAX for an empty cell
      if (z == std::numeric_limits<int32_t>::max() || int64_t(z) > limit) continue;
      g.sum += z;
      ++g.count;
    }
  }
  return g;
}
float height_above_local_ground(float mean, const LocalGround& g, double hz) {
  return float(double(mean) - double(g.sum) / double(g.count) * hz);
}

// 12: twice the ground of a slope through cell (r, c), the lowest sum of the min Z of two
// occupied cells opposite each other about it in the window (the cell itself counts as its own
// opposite; the caller's cell is occupied). Integer sums: exact on every backend.
int64_t sloped_ground_z2(const std::vector<int32_t>& zlo, int n, int r, int c, int R) {
  constexpr int32_t kEmpty = std::numeric_limits<int32_t>::max();
  int64_t best = 2 * int64_t(zlo[size_t(r) * n + c]);
  for (int dr = 0; dr <= R; ++dr) {
    for (int dc = -R; dc <= R; ++dc) {
      if (dr == 0 && dc <= 0) continue;  // each pair once; the cell itself is `best` already
      const int r1 = r + dr, c1 = c + dc, r2 = r - dr, c2 = c - dc;
      if (r1 >= n || r2 < 0 || c1 < 0 || c1 >= n || c2 < 0 || c2 >= n) continue;
      const int32_t a = zlo[size_t(r1) * n + c1], b = zlo[size_t(r2) * n + c2];
      if (a == kEmpty || b == kEmpty) continue;
      best = std::min(best, int64_t(a) + int64_t(b));
    }
  }
  return best;
}

// Features 5 (from features 0 and 1 of the 8-neighbours), 6 (from the min/max Z of the
// cells in the window; the window minimum taken separably, rows then columns) and 7 (max Z and
// the 8-neighbours' min Z) as shaders/cell_features_rowmin.comp and cell_features_step.comp
// compute them.
// Also 9 (the 3 x 3 block's remission sums and counts), 10 (the cell's range) and 11 (the
// window's low cells: min Z within kLocalGroundBand of the window minimum).
void add_neighbourhood(CellFeatures& f, CellFeatureScratch& s, bool remission, const GridSpec& grid,
                       std::span<const float> count_scale, WorkerPool* pool) {
  const int R = grid.ground_window_cells();
  const int n = f.rows, F = f.features;
  const std::vector<int32_t>& zlo = s.zlo;
  const std::vector<int32_t>& zhi = s.zhi;
  const std::vector<uint64_t>& rsum = s.rsum;
  const std::vector<int32_t>& across = s.across;  // row minima (own_rows_features)
  const int parts = pool ? pool->size() : 1;
  // Each part writes its own rows' cells and reads its neighbours' count, mean and Z range,
  // which the moments wrote before: no part reads what another writes.
  for_parts(pool, [&](int t) {
    const auto [r0, r1] = WorkerPool::split(n, t, parts);
    for (int r = r0; r < r1; ++r) {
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
        int32_t ground = std::numeric_limits<int32_t>::max();
        for (int rr = std::max(0, r - R); rr <= std::min(n - 1, r + R); ++rr)
          ground = std::min(ground, across[size_t(rr) * n + c]);
        cell[kHeightAboveGround] =
            float((double(zhi[size_t(r) * n + c]) - double(ground)) * (1.0 / 1048576.0));
        {  // 7: max Z - the mean min Z of the occupied 8-neighbours (exact integer sum)
          int64_t sum = 0;
          int64_t cnt = 0;
          for (int dr = -1; dr <= 1; ++dr) {
            for (int dc = -1; dc <= 1; ++dc) {
              int rr = r + dr, cc = c + dc;
              if ((dr == 0 && dc == 0) || rr < 0 || cc < 0 || rr >= n || cc >= n) continue;
              if (f.values[(size_t(rr) * n + cc) * F] == 0.0f) continue;
              sum += zlo[size_t(rr) * n + cc];
              ++cnt;
            }
          }
          cell[kHeightAboveNeighbours] =
              cnt ? float((double(zhi[size_t(r) * n + c]) - double(sum) / double(cnt)) *
                          (1.0 / 1048576.0))
                  : 0.0f;
        }
        cell[kRemissionNeighbourhood] = remission ? block_remission(f, rsum, r, c) : NAN;
        cell[kRange] = cell_range(grid, r, c);
        cell[kHeightAboveLocalGround] = height_above_local_ground(
            cell[kMeanHeight], local_ground_z(f, zlo, r, c, R, ground), 1.0 / 1048576.0);
        // The pair's mean as a two-cell local ground: the same double operations as feature 11.
        cell[kHeightAboveSlopedGround] = height_above_local_ground(
            cell[kMeanHeight], LocalGround{sloped_ground_z2(zlo, n, r, c, R), 2}, 1.0 / 1048576.0);
        // 13: one float product, as cell_features_step.comp
        cell[kCountRatio] =
            count_scale.empty() ? NAN : cell[kCount] * count_scale[size_t(r) * n + c];
      }
    }
  });
}

}  // namespace

namespace {
// bin_point with the grid's constants computed once per cloud, not per point.
struct GridConstants {
  int n;
  float half, inv;
  explicit GridConstants(const GridSpec& g)
      : n(g.cells_per_side()), half(g.half_extent()), inv(g.inv_cell()) {}
};

inline bool bin_point(const GridConstants& g, const io::Point& p, BinnedPoint* out) {
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
      !(std::abs(p.z) < kMaxAbsZ))
    return false;
  const float u = (g.half - p.x) * g.inv,
              v = (g.half - p.y) * g.inv;  // as cell_index (-ffp-contract=off)
  if (!(u >= 0.0f && u < float(g.n) && v >= 0.0f && v < float(g.n))) return false;
  const int row = int(u), col = int(v);
  if (row >= g.n || col >= g.n) return false;
  out->cell = uint32_t(row) * uint32_t(g.n) + uint32_t(col);
  out->u = uint32_t((u - float(row)) * 65536.0f);  // exact difference, exact scaling, floor
  out->v = uint32_t((v - float(col)) * 65536.0f);
  out->z = int32_t(std::nearbyint(p.z * 1048576.0f));  // round half to even (default mode)
  out->r = quantise_remission(p.intensity);
  return true;
}
}  // namespace

bool bin_point(const GridSpec& g, const io::Point& p, BinnedPoint* out) {
  return bin_point(GridConstants(g), p, out);
}

void CellMoments::add(const BinnedPoint& p) {
  ++n;
  su += p.u;
  sv += p.v;
  sz += p.z;
  suu += uint64_t(p.u) * p.u;
  svv += uint64_t(p.v) * p.v;
  suv += uint64_t(p.u) * p.v;
  suz += __int128(int64_t(p.u) * p.z);
  svz += __int128(int64_t(p.v) * p.z);
  szz += __int128(int64_t(p.z) * p.z);
  z_min = std::min(z_min, p.z);
  z_max = std::max(z_max, p.z);
  sr += p.r;
}

void features_from_moments(const CellMoments& m, float cell_m, float ridge, float* out) {
  if (m.n == 0) return;
  // The same double operations, in the same order, as shaders/cell_features.comp.
  constexpr double hz = 1.0 / 1048576.0;
  const double dn = double(m.n), inv_n = 1.0 / dn;
  const double su = double(m.su), sv = double(m.sv), sz = double(m.sz);
  const double Suu = double(m.suu) - su * su * inv_n;
  const double Svv = double(m.svv) - sv * sv * inv_n;
  const double Suv = double(m.suv) - su * sv * inv_n;
  const double Suz = pair_value(m.suz) - su * sz * inv_n;
  const double Svz = pair_value(m.svz) - sv * sz * inv_n;
  const double Szz = pair_value(m.szz) - sz * sz * inv_n;
  const double hx = double(cell_m) / 65536.0;
  const double sxx = Suu * hx * hx, syy = Svv * hx * hx, sxy = Suv * hx * hx;
  const double sxz = Suz * hx * hz, syz = Svz * hx * hz, szz = std::max(Szz, 0.0) * hz * hz;
  const double lambda = dn * double(ridge);
  const double A = sxx + lambda, C = syy + lambda;
  const double inv_det = 1.0 / (A * C - sxy * sxy);
  const double a = (C * sxz - sxy * syz) * inv_det, b = (A * syz - sxy * sxz) * inv_det;
  const double fit = a * (a * sxx + b * sxy) + b * (a * sxy + b * syy);
  const double ssr = std::max(0.0, szz - 2.0 * (a * sxz + b * syz) + fit);
  out[kCount] = float(m.n);
  out[kMeanHeight] = float(sz * inv_n * hz);
  out[kHeightStd] = float(std::sqrt(szz * inv_n));
  out[kHeightRange] = float((double(m.z_max) - double(m.z_min)) * hz);
  out[kHeightDisturbance] = float(std::sqrt(ssr * inv_n));
}

uint32_t quantise_remission(float r) {
  const float c = std::isnan(r) ? 0.0f : std::clamp(r, 0.0f, 1.0f);
  return uint32_t(std::nearbyint(c * kRemissionScale));  // round half to even, as roundEven
}

bool has_remission(std::span<const io::Point> points) {
  for (const auto& p : points)
    if (std::isfinite(p.intensity) && p.intensity != 0.0f) return true;
  return false;
}

float cell_range(const GridSpec& grid, int row, int col) {
  const int n = grid.cells_per_side();
  const double ri = double(n - 1 - 2 * row), ci = double(n - 1 - 2 * col);  // 2 x centre / cell
  return float(std::sqrt(ri * ri + ci * ci) * (0.5 * double(grid.cell_m)));
}

float remission_mean(const CellMoments& m) {
  return float(double(m.sr) * (1.0 / double(m.n)) * (1.0 / double(kRemissionScale)));
}

namespace {
// The CPU path in parts (one part without a pool), as three jobs:
// 1. bin_part: each part bins its share of the points into a bucket per part of the rows;
// 2. own_rows: each part accumulates the moments of the cells of its share of the rows from
//    every part's points in input order (exact integer sums: the same moments whatever the
//    split), with a finite GridSpec::height_cap_m first each cell's lowest Z and then only the
//    points within the cap (as the shaders read each cell's points twice); then its cells'
//    features 0..4 and remission_mean, their Z range and remission sums, and the row minima of
//    the height_above_ground window (the separable window's first half, along its own rows);
// 3. add_neighbourhood: the features that read other rows.
// The moments of the cells the previous call occupied are reset first; the rest stay reset.
// `occupied` lists each part's cells after the previous part's, in the order first binned.
struct CpuJob {
  std::span<const io::Point> points;
  const GridSpec& grid;
  CellFeatureScratch& s;
  CellFeatures& f;
  GridConstants gc;
  int n, parts;
  bool remission;
  std::array<size_t, WorkerPool::kMaxThreads> lost{};

  std::pair<int, int> point_span(int t) const {
    return WorkerPool::split(int(points.size()), t, parts);
  }

  // Part t's points into one bucket per part whose rows hold their cells (in input order).
  void bin_part(int t) {
    const auto [p0, p1] = point_span(t);
    std::vector<BinnedPoint>* buckets = &s.part_points[size_t(t) * size_t(parts)];
    for (int d = 0; d < parts; ++d) buckets[d].clear();
    BinnedPoint b;
    for (int i = p0; i < p1; ++i) {
      if (bin_point(gc, points[size_t(i)], &b))
        buckets[s.row_part[b.cell / uint32_t(n)]].push_back(b);
      else
        ++lost[size_t(t)];
    }
  }

  // Every point whose cell lies in part t's rows, in input order (part q's bucket for t, q in
  // order).
  template <class Fn>
  void each_point_of(int t, Fn&& fn) const {
    for (int q = 0; q < parts; ++q)
      for (const BinnedPoint& b : s.part_points[size_t(q) * size_t(parts) + size_t(t)]) fn(b);
  }

  void own_rows(int t) {
    const auto [r0, r1] = WorkerPool::split(n, t, parts);
    const uint32_t c0 = uint32_t(r0) * uint32_t(n), c1 = uint32_t(r1) * uint32_t(n);
    std::vector<uint32_t>& occupied = s.part_occupied[size_t(t)];
    occupied.clear();
    const auto add = [&](const BinnedPoint& b) {
      CellMoments& m = s.moments[b.cell];
      if (m.n == 0) occupied.push_back(b.cell);
      m.add(b);
    };
    if (!std::isfinite(grid.height_cap_m)) {
      each_point_of(t, add);
    } else {
      const int64_t cap = grid.height_cap_z();
      std::fill(s.lowest.begin() + c0, s.lowest.begin() + c1, std::numeric_limits<int32_t>::max());
      each_point_of(
          t, [&](const BinnedPoint& b) { s.lowest[b.cell] = std::min(s.lowest[b.cell], b.z); });
      each_point_of(t, [&](const BinnedPoint& b) {
        if (int64_t(b.z) - int64_t(s.lowest[b.cell]) <= cap) add(b);
      });
    }
    std::fill(s.zlo.begin() + c0, s.zlo.begin() + c1, std::numeric_limits<int32_t>::max());
    std::fill(s.zhi.begin() + c0, s.zhi.begin() + c1, -std::numeric_limits<int32_t>::max() - 1);
    std::fill(s.rsum.begin() + c0, s.rsum.begin() + c1, 0);
    for (uint32_t cell : occupied) {
      const CellMoments& m = s.moments[cell];
      float* out = &f.values[size_t(cell) * kCellFeatureCount];
      features_from_moments(m, grid.cell_m, kDisturbanceRidge, out);
      out[kRemissionMean] = remission ? remission_mean(m) : NAN;
      s.zlo[cell] = m.z_min;
      s.zhi[cell] = m.z_max;
      s.rsum[cell] = m.sr;
    }
    const int R = grid.ground_window_cells();  // lowest min Z over columns c-R..c+R of a row
    for (int r = r0; r < r1; ++r) {
      for (int c = 0; c < n; ++c) {
        int32_t m = std::numeric_limits<int32_t>::max();
        for (int cc = std::max(0, c - R); cc <= std::min(n - 1, c + R); ++cc)
          m = std::min(m, s.zlo[size_t(r) * n + cc]);
        s.across[size_t(r) * n + c] = m;
      }
    }
  }
};
}  // namespace

void compute_cell_features_cpu(std::span<const io::Point> points, const GridSpec& grid,
                               std::span<const float> count_scale, CellFeatureScratch& scratch,
                               CellFeatures& f, WorkerPool* pool) {
  grid.validate();
  const int n = grid.cells_per_side();
  const size_t cells = size_t(n) * size_t(n);
  if (!count_scale.empty() && count_scale.size() != cells)
    throw std::invalid_argument("cell features: the count scale has " +
                                std::to_string(count_scale.size()) + " entries for " +
                                std::to_string(cells) + " cells");
  f.rows = f.cols = n;
  f.features = kCellFeatureCount;
  f.dropped_points = 0;
  f.values.assign(cells * kCellFeatureCount, 0.0f);
  CellFeatureScratch& s = scratch;
  if (s.moments.size() != cells) {
    s.moments.assign(cells, CellMoments{});
    s.occupied.clear();
  }
  for (uint32_t cell : s.occupied) s.moments[cell] = CellMoments{};
  s.occupied.clear();
  const int parts = pool ? pool->size() : 1;
  s.part_occupied.resize(size_t(parts));
  for (int t = 0; t < parts; ++t) {  // room for every cell of a part's rows: no growth later
    const auto [r0, r1] = WorkerPool::split(n, t, parts);
    s.part_occupied[size_t(t)].reserve(size_t(r1 - r0) * size_t(n));
  }
  s.occupied.reserve(cells);
  s.part_points.resize(size_t(parts) * size_t(parts));
  s.row_part.resize(size_t(n));
  for (int t = 0; t < parts; ++t) {
    const auto [r0, r1] = WorkerPool::split(n, t, parts);
    std::fill(s.row_part.begin() + r0, s.row_part.begin() + r1, uint16_t(t));
  }
  s.lowest.resize(std::isfinite(grid.height_cap_m) ? cells : 0);
  s.zlo.resize(cells);
  s.zhi.resize(cells);
  s.rsum.resize(cells);
  s.across.resize(cells);
  CpuJob job{points, grid, s, f, GridConstants(grid), n, parts, has_remission(points)};
  for_parts(pool, [&](int t) { job.bin_part(t); });
  for (int t = 0; t < parts; ++t) f.dropped_points += job.lost[size_t(t)];
  for_parts(pool, [&](int t) { job.own_rows(t); });
  for (const auto& part : s.part_occupied)
    s.occupied.insert(s.occupied.end(), part.begin(), part.end());
  add_neighbourhood(f, s, job.remission, grid, count_scale, pool);
}

CellFeatures compute_cell_features_cpu(std::span<const io::Point> points, const GridSpec& grid,
                                       std::span<const float> count_scale) {
  CellFeatureScratch scratch;
  CellFeatures f;
  compute_cell_features_cpu(points, grid, count_scale, scratch, f);
  return f;
}

// ---- Vulkan ------------------------------------------------------------------------------

namespace {
size_t round4(size_t n) { return (n + 3) & ~size_t(3); }
size_t checked_max_points(size_t max_points) {
  if (max_points >= (size_t(1) << 24)) {
    throw std::invalid_argument("CellFeaturePass: " + std::to_string(max_points) +
                                " points is more than the 2^24 - 1 the exact 64-bit sums allow");
  }
  return max_points;
}
// The shader of a 64-bit pass for the moment path: NAME or NAME_i32.
std::string variant(const char* name, MomentPath path) {
  return path == MomentPath::Int64 ? std::string(name) : std::string(name) + "_i32";
}
}  // namespace

MomentPath resolve_moment_path(MomentPath path, const DeviceInfo& info) {
  if (path != MomentPath::Auto) return path;
  return info.int64_float64 ? MomentPath::Int64 : MomentPath::Int32Pairs;
}

namespace {
constexpr uint32_t kNTableMax = 4096;  // 1/n, n * ridge tabled for n < this
// Specialization constant 3 (F) of every cell_features* shader that writes features.
constexpr uint32_t kFeaturesPerCell = kCellFeatureCount;
bool int32_pairs(MomentPath p) { return p == MomentPath::Int32Pairs; }
// The int32-pair path's feature shaders, by step.
std::string features_shader(MomentPath path) {
  return int32_pairs(path) ? "cell_features_i32_clear" : "cell_features";
}
}  // namespace

CellFeaturePass::CellFeaturePass(Context& ctx, const GridSpec& grid, size_t max_points,
                                 MomentPath path)
    : ctx_(ctx),
      grid_((grid.validate(), grid)),
      max_points_(checked_max_points(max_points)),
      path_(resolve_moment_path(path, ctx.info())),
      n_(uint32_t(grid.cells_per_side())),
      cells_(n_ * n_),
      points_buf_(ctx, max_points),
      rank_(ctx, max_points),
      counts_(ctx, round4(cells_)),
      offsets_(ctx, round4(cells_) * 2),
      sorted_(ctx, max_points + 3 * size_t(cells_) + 4),  // each cell's run padded to 4 slots
      features_(ctx, size_t(cells_) * kCellFeatureCount),
      rem_(ctx, max_points + 3 * size_t(cells_) + 4),
      range_(ctx, cells_),
      count_scale_(ctx, cells_),
      ext_(ctx, size_t(cells_) * 4),
      rowmin_(ctx, cells_),
      occupied_(ctx,
                int32_pairs(path_) ? std::max<size_t>(1, std::min<size_t>(cells_, max_points)) : 1),
      work_(ctx, 4),
      ntable_(ctx, int32_pairs(path_) ? size_t(kNTableMax) * 4 : 4),
      count_k_(ctx, "cell_features_bin_count", {64, 1, 1}),
      scan_k_(ctx, variant("cell_features_bin_scan", path_), {256, 1, 1}),
      scatter_k_(ctx, variant("cell_features_bin_scatter", path_), {64, 1, 1}),
      features_k_(ctx, features_shader(path_), {8, 8, 1}, {kFeaturesPerCell}),
      rowmin_k_(ctx, "cell_features_rowmin", {8, 8, 1}),
      step_k_(
          ctx, variant("cell_features_step", path_),
          int32_pairs(path_) ? std::array<uint32_t, 3>{64, 1, 1} : std::array<uint32_t, 3>{8, 8, 1},
          {kFeaturesPerCell}),
      list_(ctx) {
  counts_.fill_bytes(0);  // from here on bin_points_scan leaves the counts zero after every scan
  sorted_.fill_bytes(0);  // padding slots are never read, but keep them defined
  rem_.fill_bytes(0);
  std::vector<float> ranges(cells_);
  for (uint32_t r = 0; r < n_; ++r)
    for (uint32_t c = 0; c < n_; ++c)
      ranges[size_t(r) * n_ + c] = cell_range(grid_, int(r), int(c));
  range_.upload(ranges);
  if (int32_pairs(path_)) {
    // The soft-double features of the listed cells (straight-line lean soft double, on GPUs and
    // CPU devices alike); hx = cell_m / 65536 a power of two (0.5 m, 0.25 m, ...) makes its
    // multiplications exponent shifts (specialization constants 4 and 5).
    int e = 0;
    const double hx = double(grid_.cell_m) / 65536.0;
    const bool pow2 = std::frexp(hx, &e) == 0.5;
    soft_k_ = std::make_unique<Kernel>(
        ctx, "cell_features_i32", std::array<uint32_t, 3>{64, 1, 1},
        std::vector<uint32_t>{kFeaturesPerCell, pow2 ? 1u : 0u, uint32_t(e - 1)});
    // 1 / n and n * ridge as the CPU computes them (features_from_moments), for small n.
    std::vector<uint32_t> t(size_t(kNTableMax) * 4, 0);
    for (uint32_t k = 1; k < kNTableMax; ++k) {
      const double dn = double(k), inv = 1.0 / dn, lambda = dn * double(kDisturbanceRidge);
      std::memcpy(&t[size_t(k) * 4], &inv, 8);
      std::memcpy(&t[size_t(k) * 4 + 2], &lambda, 8);
    }
    ntable_.upload(t);
    table_n_ = kNTableMax;
  }
}

void CellFeaturePass::upload(std::span<const io::Point> points,
                             std::span<const float> count_scale) {
  if (points.size() > max_points_) {
    throw std::invalid_argument("CellFeaturePass: " + std::to_string(points.size()) +
                                " points exceed the " + std::to_string(max_points_) +
                                " it was made for");
  }
  if (!count_scale.empty() && count_scale.size() != cells_)
    throw std::invalid_argument("CellFeaturePass: the count scale has " +
                                std::to_string(count_scale.size()) + " entries for " +
                                std::to_string(cells_) + " cells");
  if (!count_scale.empty()) {
    count_scale_.upload(count_scale);
    count_scale_nan_ = false;
  } else if (!count_scale_nan_) {
    count_scale_.upload(std::vector<float>(cells_, NAN));
    count_scale_nan_ = true;
  }
  points_ = uint32_t(points.size());
  remission_ = has_remission(points);
  points_buf_.upload(points);
  if (points_ != recorded_points_ || remission_ != recorded_remission_)
    list_recorded_ = false;  // the count and the remission flag are in the push constants
}

void CellFeaturePass::record(CommandList& list) {
  const BinPush bin{points_, n_, grid_.half_extent(), grid_.inv_cell()};
  const uint32_t cap = uint32_t(std::min<int64_t>(grid_.height_cap_z(), 0xffffffffll));
  const uint32_t rem = remission_ ? 1u : 0u;
  const CellFeaturePush fp{
      n_, grid_.ground_window_cells(), grid_.cell_m, kDisturbanceRidge, cap, rem, 0, 0};
  const NeighbourhoodPush np{n_, grid_.ground_window_cells(), rem,
                             uint32_t(std::llround(double(kLocalGroundBand) * 1048576.0))};
  const bool i32 = int32_pairs(path_);
  list.begin_region("bin_points_count");
  list.dispatch(count_k_, {&points_buf_, &rank_, &counts_}, bin, {std::max(points_, 1u)});
  list.end_region();
  list.begin_region("bin_points_scan");
  if (i32)
    list.dispatch_groups(scan_k_, {&counts_, &offsets_, &work_, &occupied_}, bin, {1, 1, 1});
  else
    list.dispatch_groups(scan_k_, {&counts_, &offsets_}, bin, {1, 1, 1});
  list.end_region();
  list.begin_region("bin_points_scatter");
  list.dispatch(scatter_k_, {&points_buf_, &rank_, &offsets_, &sorted_, &rem_}, bin,
                {std::max(points_, 1u)});
  list.end_region();
  if (i32) {
    // The empty cells' values; then sums and soft double over the occupied cells only.
    list.begin_region("cell_features_clear");
    list.dispatch(features_k_, {&offsets_, &features_, &ext_}, fp, {n_, n_});
    list.end_region();
    SoftFeaturePush sp{table_n_, 0, {0, 0}, {0, 0}, cap, rem};
    const double hx = double(grid_.cell_m) / 65536.0, ridge = double(kDisturbanceRidge);
    std::memcpy(sp.hx, &hx, 8);
    std::memcpy(sp.ridge, &ridge, 8);
    list.begin_region("cell_features");
    list.dispatch_indirect(
        *soft_k_, {&sorted_, &offsets_, &features_, &ext_, &work_, &occupied_, &ntable_, &rem_}, sp,
        work_, 0);
    list.end_region();
  } else {
    list.begin_region("cell_features");
    list.dispatch(features_k_, {&sorted_, &offsets_, &features_, &ext_, &rem_}, fp, {n_, n_});
    list.end_region();
  }
  list.begin_region("cell_features_rowmin");
  list.dispatch(rowmin_k_, {&ext_, &rowmin_}, np, {n_, n_});
  list.end_region();
  list.begin_region("cell_features_step");
  if (i32)
    list.dispatch_indirect(
        step_k_, {&features_, &ext_, &rowmin_, &range_, &work_, &occupied_, &count_scale_}, np,
        work_, 0);
  else
    list.dispatch(step_k_, {&features_, &ext_, &rowmin_, &range_, &count_scale_}, np, {n_, n_});
  list.end_region();
  recorded_points_ = points_;
  recorded_remission_ = remission_;
}

void CellFeaturePass::run(std::span<const io::Point> points, Profiler* profiler,
                          std::span<const float> count_scale) {
  upload(points, count_scale);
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
  // The points binned (the count feature leaves out those above the height cap).
  const std::vector<uint32_t> offs = offsets_.download();
  size_t binned = 0;
  for (size_t c = 0; c < size_t(cells_); ++c) binned += offs[2 * c + 1];
  f.dropped_points = points_ - binned;
  return f;
}

CellFeatures compute_cell_features_vulkan(Context& ctx, const io::PointCloud& cloud,
                                          const GridSpec& grid, Profiler* profiler, MomentPath path,
                                          std::span<const float> count_scale) {
  CellFeaturePass pass(ctx, grid, cloud.size(), path);
  pass.run(cloud, profiler, count_scale);
  return pass.download();
}

}  // namespace vkt::grid
