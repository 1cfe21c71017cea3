// SPDX-License-Identifier: Apache-2.0
// Binning and cell features: definitions on hand-made cells, the documented orientation, and
// the Vulkan passes against the CPU reference (counts exact, features within 1e-5 relative).
// Shaders exercised against their CPU reference here: cell_features_bin_count,
// cell_features_bin_scan, cell_features_bin_scatter, cell_features, cell_features_rowmin,
// cell_features_step, and the int32-pair path's cell_features_bin_scan_i32 (with the
// occupied-cell list), cell_features_bin_scatter_i32, cell_features_i32_clear,
// cell_features_i32 (soft double over the listed cells, one form on every device) and
// cell_features_step_i32 (MomentPaths/*/Int32Pairs, CellFeaturesInt32Pairs.*; soft_f64.glsl
// itself in soft_f64_test.cpp).
#include "host/grid/cell_features.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <algorithm>
#include <bit>
#include <random>
#include <string>
#include <vector>

#include "host/common/worker_pool.h"
#include "tests/support/vk_test.h"

namespace vkt::grid {
namespace {

// Random points: most in the grid, some outside, a few NaN/Inf; heights with slopes and bumps.
io::PointCloud random_cloud(size_t n, float extent, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-extent, extent), u(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.05f);
  io::PointCloud c(n);
  for (auto& p : c) {
    p.x = xy(rng);
    p.y = xy(rng);
    p.z = -1.8f + 0.05f * p.x + (u(rng) < 0.1f ? 1.5f * u(rng) : 0.0f) + noise(rng);
    p.intensity = u(rng);
  }
  for (size_t i = 7; i < n; i += 997) c[i].x = std::numeric_limits<float>::quiet_NaN();
  for (size_t i = 11; i < n; i += 1499) c[i].z = std::numeric_limits<float>::infinity();
  return c;
}

// The float definitions of cell_features.h evaluated in double, two passes over the raw
// (unquantised) points of each cell: what the exact-moment features approximate.
CellFeatures float_definitions(const io::PointCloud& cloud, const GridSpec& g) {
  const int n = g.cells_per_side();
  std::vector<std::vector<io::Point>> by_cell(size_t(n) * n);
  for (const auto& p : cloud) {
    int64_t c = std::isfinite(p.z) && std::abs(p.z) < kMaxAbsZ ? cell_index(g, p.x, p.y) : -1;
    if (c >= 0) by_cell[size_t(c)].push_back(p);
  }
  const bool remission = has_remission(cloud);
  CellFeatures f;
  f.dropped_points = cloud.size();
  for (const auto& v : by_cell) f.dropped_points -= v.size();
  f.rows = f.cols = n;
  f.features = kCellFeatureCount;
  f.values.assign(by_cell.size() * kCellFeatureCount, 0.0f);
  std::vector<double> zlo(by_cell.size(), INFINITY), zhi(by_cell.size(), -INFINITY),
      mean(by_cell.size(), 0);
  for (size_t c = 0; c < by_cell.size(); ++c) {
    const auto& pts = by_cell[c];
    if (pts.empty()) continue;
    const double cx = g.cell_center_x(int(c) / n), cy = g.cell_center_y(int(c) % n),
                 dn = double(pts.size());
    double mx = 0, my = 0, mz = 0;
    for (const auto& p : pts)
      mx += p.x - cx, my += p.y - cy, mz += p.z, zlo[c] = std::min(zlo[c], double(p.z)),
                                                 zhi[c] = std::max(zhi[c], double(p.z));
    mx /= dn, my /= dn, mz /= dn;
    double sxx = 0, syy = 0, sxy = 0, sxz = 0, syz = 0, szz = 0;
    for (const auto& p : pts) {
      const double dx = p.x - cx - mx, dy = p.y - cy - my, dz = p.z - mz;
      sxx += dx * dx, syy += dy * dy, sxy += dx * dy, sxz += dx * dz, syz += dy * dz,
          szz += dz * dz;
    }
    const double lambda = dn * double(kDisturbanceRidge), A = sxx + lambda, C = syy + lambda,
                 det = A * C - sxy * sxy;
    const double a = (C * sxz - sxy * syz) / det, b = (A * syz - sxy * sxz) / det;
    const double ssr = std::max(
        0.0, szz - 2 * (a * sxz + b * syz) + a * (a * sxx + b * sxy) + b * (a * sxy + b * syy));
    float* o = &f.values[c * kCellFeatureCount];
    o[kCount] = float(dn);
    o[kMeanHeight] = float(mz);
    o[kHeightStd] = float(std::sqrt(szz / dn));
    o[kHeightRange] = float(zhi[c] - zlo[c]);
    o[kHeightDisturbance] = float(std::sqrt(ssr / dn));
    mean[c] = mz;
  }
  const int R = g.ground_window_cells();
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const size_t k = size_t(r) * n + c;
      if (by_cell[k].empty()) continue;
      double step = 0, ground = INFINITY, nsum = 0;
      int ncount = 0;
      for (int rr = std::max(0, r - R); rr <= std::min(n - 1, r + R); ++rr)
        for (int cc = std::max(0, c - R); cc <= std::min(n - 1, c + R); ++cc) {
          const size_t q = size_t(rr) * n + cc;
          ground = std::min(ground, zlo[q]);
          if (std::abs(rr - r) <= 1 && std::abs(cc - c) <= 1 && !by_cell[q].empty())
            step = std::max(step, std::abs(mean[q] - mean[k]));
          if (std::abs(rr - r) <= 1 && std::abs(cc - c) <= 1 && q != k && !by_cell[q].empty())
            nsum += zlo[q], ++ncount;
        }
      f.values[k * kCellFeatureCount + kMaxStep] = float(step);
      f.values[k * kCellFeatureCount + kHeightAboveGround] = float(zhi[k] - ground);
      f.values[k * kCellFeatureCount + kHeightAboveNeighbours] =
          ncount ? float(zhi[k] - nsum / ncount) : 0.0f;
      // 8-11: remission of the cell and of its 3 x 3 block (quantised values, the definition),
      // the centre's range, the mean height above the window's low cells.
      double rs = 0, bs = 0, bn = 0, gsum = 0, gcnt = 0;
      for (const auto& p : by_cell[k]) rs += quantise_remission(p.intensity);
      for (int rr = std::max(0, r - 1); rr <= std::min(n - 1, r + 1); ++rr)
        for (int cc = std::max(0, c - 1); cc <= std::min(n - 1, c + 1); ++cc)
          for (const auto& p : by_cell[size_t(rr) * n + cc])
            bs += quantise_remission(p.intensity), ++bn;
      for (int rr = std::max(0, r - R); rr <= std::min(n - 1, r + R); ++rr)
        for (int cc = std::max(0, c - R); cc <= std::min(n - 1, c + R); ++cc) {
          const double z = zlo[size_t(rr) * n + cc];
          if (std::isfinite(z) && z <= ground + double(kLocalGroundBand)) gsum += z, ++gcnt;
        }
      float* o = &f.values[k * kCellFeatureCount];
      o[kRemissionMean] = remission ? float(rs / double(by_cell[k].size()) / 255.0) : NAN;
      o[kRemissionNeighbourhood] = remission ? float(bs / bn / 255.0) : NAN;
      o[kRange] = float(std::hypot(double(g.cell_center_x(r)), double(g.cell_center_y(c))));
      o[kHeightAboveLocalGround] = float(mean[k] - gsum / gcnt);
      // 12: the lowest mean min z of two occupied cells opposite about the cell (itself too).
      double pair = zlo[k];
      for (int dr = -R; dr <= R; ++dr)
        for (int dc = -R; dc <= R; ++dc) {
          const int r1 = r + dr, c1 = c + dc, r2 = r - dr, c2 = c - dc;
          if (std::min({r1, c1, r2, c2}) < 0 || std::max({r1, c1, r2, c2}) >= n) continue;
          const size_t q1 = size_t(r1) * n + c1, q2 = size_t(r2) * n + c2;
          if (!by_cell[q1].empty() && !by_cell[q2].empty())
            pair = std::min(pair, (zlo[q1] + zlo[q2]) / 2);
        }
      o[kHeightAboveSlopedGround] = float(mean[k] - pair);
      o[kCountRatio] = NAN;  // no count scale given: the sensor is not known
    }
  return f;
}

// Planar patches (tilted, 2 mm noise) and a few tall outliers: near-zero residuals.
io::PointCloud smooth_cloud(size_t n, float extent, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> xy(-extent, extent), u(0.0f, 1.0f);
  std::normal_distribution<float> noise(0.0f, 0.002f);
  io::PointCloud c(n);
  for (auto& p : c) {
    p.x = xy(rng);
    p.y = xy(rng);
    p.z = -1.8f + 0.08f * p.x - 0.03f * p.y + noise(rng) + (u(rng) < 0.01f ? 2.0f : 0.0f);
    p.intensity = 0.5f;
  }
  return c;
}

// disturbance_rel: the relative tolerance of height_disturbance (the others: 1e-5).
void expect_equivalent(const CellFeatures& got, const CellFeatures& ref,
                       float disturbance_rel = 1e-5f) {
  ASSERT_EQ(got.rows, ref.rows);
  ASSERT_EQ(got.cols, ref.cols);
  ASSERT_EQ(got.features, ref.features);
  ASSERT_EQ(got.values.size(), ref.values.size());
  EXPECT_EQ(got.dropped_points, ref.dropped_points);
  size_t occupied = 0;
  for (size_t i = 0; i < ref.values.size(); ++i) {
    int k = int(i % size_t(ref.features));
    float g = got.values[i], r = ref.values[i];
    if (std::isnan(r)) {  // remission features of a scan without remission
      ASSERT_TRUE(std::isnan(g)) << cell_feature_names()[size_t(k)] << " of cell "
                                 << i / size_t(ref.features);
      continue;
    }
    ASSERT_FALSE(std::isnan(g)) << "element " << i;
    if (k == kCount) {
      ASSERT_EQ(g, r) << "count of cell " << i / size_t(ref.features);
      occupied += r > 0;
    } else {
      // 1e-5 relative, with a 1e-6 m floor for values that are zero up to rounding.
      const float rel = k == kHeightDisturbance ? disturbance_rel : 1e-5f;
      ASSERT_LE(std::abs(g - r), rel * std::abs(r) + 1e-6f)
          << cell_feature_names()[size_t(k)] << " of cell " << i / size_t(ref.features) << ": " << g
          << " vs " << r;
    }
  }
  EXPECT_GT(occupied, 0u);
}

TEST(CellFeatures, NamesCountFirst) {
  auto names = cell_feature_names();
  ASSERT_EQ(int(names.size()), kCellFeatureCount);
  EXPECT_EQ(names[0], "count");
  EXPECT_EQ(cell_feature_index("max_step"), kMaxStep);
  EXPECT_EQ(names[6], "height_above_ground");
  EXPECT_EQ(cell_feature_index("height_above_ground"), kHeightAboveGround);
  EXPECT_EQ(cell_feature_index("nope"), -1);
}

// The table is what the energy, the training and the CLI read: one well-formed row a feature.
TEST(CellFeatures, TableRowsAreWellFormed) {
  auto names = cell_feature_names();
  for (size_t k = 0; k < kCellFeatureTable.size(); ++k) {
    const CellFeatureInfo& f = kCellFeatureTable[k];
    EXPECT_EQ(cell_feature_index(f.name), int(k)) << f.name << " named twice";
    EXPECT_EQ(find_cell_feature(f.name), &f);
    EXPECT_GE(f.min_count, 1u) << f.name;
    EXPECT_NE(std::string(f.help), "") << f.name;
    EXPECT_EQ(std::string(f.help).find('\n'), std::string::npos) << f.name << ": one line";
  }
  EXPECT_EQ(find_cell_feature("nope"), nullptr);
  EXPECT_EQ(find_cell_feature("height_disturbance")->min_count, 3u);
}

// The int32-pair variants are built from the int64 passes' sources with -DVKT_INT32_PAIRS: they
// must need neither 64-bit integers nor doubles, and every pass that writes features declares
// the feature count as specialization constant 3.
TEST(CellFeatures, Int32PairVariantsNeedNo64BitTypes) {
  for (const char* name :
       {"cell_features_bin_scan_i32", "cell_features_bin_scatter_i32", "cell_features_i32",
        "cell_features_i32_clear", "cell_features_step_i32"}) {
    const ShaderInterface s = reflect(shader_code(name));
    EXPECT_FALSE(s.int64 || s.float64) << name;
  }
  for (const char* name : {"cell_features", "cell_features_step"}) {
    const ShaderInterface s = reflect(shader_code(name));
    EXPECT_TRUE(s.int64 && s.float64) << name;
  }
  for (const char* name : {"cell_features", "cell_features_i32", "cell_features_i32_clear",
                           "cell_features_step", "cell_features_step_i32"})
    EXPECT_TRUE(reflect(shader_code(name)).specialization_ids >> 3 & 1u) << name;
}

TEST(CellFeatures, OrientationRowZeroAheadColZeroLeft) {
  GridSpec g{20.0f, 0.5f};
  ASSERT_EQ(g.cells_per_side(), 40);
  EXPECT_EQ(cell_index(g, 9.9f, 9.9f), 0);             // ahead, left
  EXPECT_EQ(cell_index(g, 9.9f, -9.9f), 39);           // ahead, right
  EXPECT_EQ(cell_index(g, -9.9f, 9.9f), 39 * 40);      // behind, left
  EXPECT_EQ(cell_index(g, 0.1f, 0.1f), 19 * 40 + 19);  // just ahead-left of the sensor
  EXPECT_EQ(cell_index(g, 10.1f, 0.0f), -1);
  EXPECT_EQ(cell_index(g, std::nanf(""), 0.0f), -1);
  EXPECT_FLOAT_EQ(g.cell_center_x(0), 9.75f);
  EXPECT_FLOAT_EQ(g.cell_center_y(39), -9.75f);
}

TEST(CellFeatures, DefinitionsOnHandMadeCells) {
  GridSpec g{10.0f, 1.0f};
  io::PointCloud c;
  // Cell (0, 0): centre x 4.5, y 4.5. A 4 x 4 lattice on a tilted plane with a +-0.1 m
  // checkerboard.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      float x = 4.125f + 0.25f * float(i), y = 4.125f + 0.25f * float(j);
      float bump = ((i + j) % 2 ? 0.1f : -0.1f);
      c.push_back({x, y, -2.0f + 0.2f * (x - 4.5f) + bump, 0.0f});
    }
  c.push_back({0.5f, 4.5f, -1.0f, 0});  // cell (4, 0): one point
  c.push_back({20.0f, 0.0f, 0.0f, 0});  // outside
  CellFeatures f = compute_cell_features_cpu(c, g);
  EXPECT_EQ(f.rows, 10);
  EXPECT_EQ(f.dropped_points, 1u);
  EXPECT_EQ(f.at(0, 0, kCount), 16.0f);
  EXPECT_NEAR(f.at(0, 0, kMeanHeight), -2.0f, 1e-6);
  EXPECT_NEAR(f.at(0, 0, kHeightRange), 0.2f * 0.75f + 0.2f, 1e-6);
  // The plane takes the slope (shrunk slightly by the ridge), the checkerboard stays: ~0.1 m.
  EXPECT_NEAR(f.at(0, 0, kHeightDisturbance), 0.1f, 0.01f);
  EXPECT_GT(f.at(0, 0, kHeightStd), f.at(0, 0, kHeightDisturbance));
  EXPECT_EQ(f.at(4, 0, kCount), 1.0f);
  EXPECT_EQ(f.at(4, 0, kHeightStd), 0.0f);
  EXPECT_EQ(f.at(4, 0, kHeightDisturbance), 0.0f);
  EXPECT_EQ(f.at(4, 0, kMaxStep), 0.0f);  // no occupied neighbour
  EXPECT_EQ(f.at(0, 1, kCount), 0.0f);
  EXPECT_EQ(f.at(0, 1, kMaxStep), 0.0f);
  io::PointCloud two = c;
  two.push_back({3.5f, 4.5f, -1.5f, 0});  // cell (1, 0), next to (0, 0)
  f = compute_cell_features_cpu(two, g);
  EXPECT_NEAR(f.at(1, 0, kMaxStep), 0.5f, 1e-6);
  EXPECT_NEAR(f.at(0, 0, kMaxStep), 0.5f, 1e-6);
}

TEST(CellFeatures, HeightAboveGroundOverTheWindow) {
  GridSpec g{10.0f, 0.5f};  // 20 x 20 cells, default window 1.5 m = 3 cells
  ASSERT_EQ(g.ground_window_cells(), 3);
  auto at = [&](int row, int col, float z) {
    return io::Point{g.cell_center_x(row), g.cell_center_y(col), z, 0.0f};
  };
  io::PointCloud c = {at(5, 5, -1.0f), at(5, 5, -0.4f),  // a bush: max -0.4
                      at(5, 8, -1.8f),                   // ground 3 columns right: in the window
                      at(5, 9, -2.5f),                   // 4 columns right: outside it
                      at(2, 2, -1.9f),    // 3 rows up, 3 columns left: corner of the window
                      at(0, 19, -1.0f)};  // alone in the grid's corner
  CellFeatures f = compute_cell_features_cpu(c, g);
  // Heights are quantised to 2^-20 m (cell_features.h, EXACT MOMENTS): differences within 1e-6 m.
  const float q = 1e-6f;
  EXPECT_NEAR(f.at(5, 5, kHeightAboveGround), -0.4f - -1.9f, q);
  EXPECT_NEAR(f.at(5, 8, kHeightAboveGround), -1.8f - -2.5f, q);  // (5, 9) is its neighbour
  EXPECT_FLOAT_EQ(f.at(5, 9, kHeightAboveGround), 0.0f);          // itself the lowest
  EXPECT_FLOAT_EQ(f.at(0, 19, kHeightAboveGround), 0.0f);         // one point: max = min
  EXPECT_FLOAT_EQ(f.at(2, 2, kHeightAboveGround), 0.0f);
  EXPECT_EQ(f.at(5, 6, kHeightAboveGround), 0.0f);  // empty
  EXPECT_EQ(f.at(5, 5, kMaxStep), 0.0f);            // no occupied 8-neighbour
  // The window is in metres: 0.5 m is one cell at 0.5 m, so (5, 5) sees only itself.
  g.ground_window_m = 0.5f;
  f = compute_cell_features_cpu(c, g);
  EXPECT_NEAR(f.at(5, 5, kHeightAboveGround), 0.6f, q);
  EXPECT_EQ(f.at(5, 5, kHeightAboveGround), f.at(5, 5, kHeightRange));  // the same integers
}

TEST(CellFeatures, HeightAboveNeighboursUsesTheOccupiedEightNeighbours) {
  GridSpec g{10.0f, 0.5f};
  auto at = [&](int row, int col, float z) {
    return io::Point{g.cell_center_x(row), g.cell_center_y(col), z, 0.0f};
  };
  io::PointCloud c = {at(5, 5, -1.5f), at(5, 5, -1.2f),  // a rock: max -1.2
                      at(4, 4, -2.0f), at(4, 4, -1.9f),  // neighbours' min: -2.0, -1.8, -1.6
                      at(6, 5, -1.8f), at(5, 6, -1.6f),
                      at(5, 7, -3.0f),                   // two columns away: not a neighbour
                      at(0, 0, -1.0f), at(1, 1, -1.4f),  // the grid's corner: one neighbour
                      at(9, 9, -1.0f)};                  // alone: 0
  CellFeatures f = compute_cell_features_cpu(c, g);
  const float q = 1e-6f;
  EXPECT_NEAR(f.at(5, 5, kHeightAboveNeighbours), -1.2f - (-2.0f - 1.8f - 1.6f) / 3.0f, q);
  EXPECT_NEAR(f.at(0, 0, kHeightAboveNeighbours), -1.0f - -1.4f, q);
  EXPECT_NEAR(f.at(1, 1, kHeightAboveNeighbours), -1.4f - -1.0f,
              q);  // below its neighbour: negative
  EXPECT_EQ(f.at(9, 9, kHeightAboveNeighbours), 0.0f);
  EXPECT_EQ(f.at(3, 3, kHeightAboveNeighbours), 0.0f);  // empty
  EXPECT_EQ(cell_feature_index("height_above_neighbours"), kHeightAboveNeighbours);
}

TEST(CellFeatures, MomentsMatchTheFloatDefinitions) {
  // The exact-moment features (quantised to 1/65536 cell and 2^-20 m) against the float
  // definitions evaluated in double on the raw points: within 1e-5 relative + 1e-6 m, except
  // height_disturbance of rough cells (steep fitted planes: the 1/65536-cell quantisation of
  // x, y times the slope), seen up to 1.6e-5 relative: 3e-5 relative + 1e-6 m.
  struct Case {
    io::PointCloud c;
    GridSpec g;
  };
  for (const Case& k : {Case{random_cloud(30000, 12.0f, 5), {20.0f, 0.5f}},
                        Case{smooth_cloud(40000, 9.0f, 6), {20.0f, 0.3f}},
                        Case{smooth_cloud(20000, 40.0f, 7), {90.0f, 2.0f}},
                        Case{random_cloud(5000, 6.0f, 8), {10.0f, 0.1f}}}) {
    SCOPED_TRACE("cell " + std::to_string(k.g.cell_m));
    expect_equivalent(compute_cell_features_cpu(k.c, k.g), float_definitions(k.c, k.g), 3e-5f);
  }
}

TEST(CellFeatures, WithoutRemissionTheRemissionFeaturesAreNaN) {
  io::PointCloud c = smooth_cloud(3000, 6.0f, 21);
  for (auto& p : c) p.intensity = 0.0f;
  c[5].intensity = NAN;  // all zero or NaN: no remission
  EXPECT_FALSE(has_remission(c));
  const GridSpec g{20.0f, 0.5f};
  CellFeatures f = compute_cell_features_cpu(c, g);
  expect_equivalent(f, float_definitions(c, g), 3e-5f);
  size_t occupied = 0;
  for (int r = 0; r < f.rows; ++r)
    for (int k = 0; k < f.cols; ++k) {
      if (f.at(r, k, kCount) == 0.0f) {
        EXPECT_EQ(f.at(r, k, kRemissionMean), 0.0f);  // empty cells stay all zeros
        continue;
      }
      ++occupied;
      EXPECT_TRUE(std::isnan(f.at(r, k, kRemissionMean)));
      EXPECT_TRUE(std::isnan(f.at(r, k, kRemissionNeighbourhood)));
      EXPECT_GT(f.at(r, k, kRange), 0.0f);
    }
  EXPECT_GT(occupied, 100u);
  c[9].intensity = 0.25f;
  EXPECT_TRUE(has_remission(c));
}

TEST(CellFeatures, RemissionIsQuantisedToEightBits) {
  EXPECT_EQ(quantise_remission(0.0f), 0u);
  EXPECT_EQ(quantise_remission(1.0f), 255u);
  EXPECT_EQ(quantise_remission(7.0f), 255u);  // clamped
  EXPECT_EQ(quantise_remission(-1.0f), 0u);
  EXPECT_EQ(quantise_remission(NAN), 0u);
  EXPECT_EQ(quantise_remission(100.0f / 255.0f), 100u);
  EXPECT_EQ(quantise_remission(0.5f), 128u);  // 127.5: half to even
}

TEST(CellFeatures, RemissionRangeAndLocalGroundOnHandMadeCells) {
  // A 10 m grid of 0.5 m cells (20 x 20, ground window r = 3): flat ground at z = -2 with
  // remission 0.2 on the left half and 0.6 on the right, and a 1.5 m wide flat block (a hedge
  // top) at z = -1.4 in its middle: 0.6 m above the ground around it.
  const GridSpec g{10.0f, 0.5f};
  io::PointCloud c;
  for (int r = 0; r < 20; ++r)
    for (int k = 0; k < 20; ++k) {
      const float x = g.cell_center_x(r), y = g.cell_center_y(k);
      const bool block = r >= 9 && r <= 11 && k >= 9 && k <= 11;
      for (int q = 0; q < 4; ++q)
        c.push_back({x + 0.1f * float(q % 2), y + 0.1f * float(q / 2), block ? -1.4f : -2.0f,
                     k < 10 ? 0.2f : 0.6f});
    }
  CellFeatures f = compute_cell_features_cpu(c, g);
  EXPECT_NEAR(f.at(2, 2, kRemissionMean), 51.0f / 255.0f, 1e-7f);    // round(0.2 * 255) = 51
  EXPECT_NEAR(f.at(2, 15, kRemissionMean), 153.0f / 255.0f, 1e-7f);  // 0.6 * 255 = 153
  EXPECT_NEAR(f.at(2, 10, kRemissionNeighbourhood), (51.0f + 2 * 153.0f) / 3.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(f.at(2, 9, kRemissionNeighbourhood), (2 * 51.0f + 153.0f) / 3.0f / 255.0f, 1e-6f);
  EXPECT_NEAR(f.at(0, 0, kRemissionNeighbourhood), 51.0f / 255.0f, 1e-7f);  // corner: 2 x 2
  EXPECT_NEAR(f.at(0, 0, kRange), std::hypot(4.75f, 4.75f), 1e-5f);
  EXPECT_NEAR(f.at(9, 10, kRange), std::hypot(0.25f, 0.25f), 1e-6f);
  EXPECT_NEAR(f.at(10, 10, kHeightAboveLocalGround), 0.6f, 1e-5f);  // the block's centre
  EXPECT_NEAR(f.at(9, 9, kHeightAboveLocalGround), 0.6f, 1e-5f);    // and its corner
  EXPECT_NEAR(f.at(3, 3, kHeightAboveLocalGround), 0.0f, 1e-6f);    // open ground
  EXPECT_NEAR(f.at(8, 8, kHeightAboveLocalGround), 0.0f, 1e-6f);    // ground by the block
  // A slope (0.3 m per cell, steeper than the 0.25 m band): the low cells are the downhill
  // side of the window, so the level is the mean of those alone, never the uphill cells.
  io::PointCloud slope;
  for (int r = 0; r < 20; ++r)
    for (int k = 0; k < 20; ++k)
      slope.push_back({g.cell_center_x(r), g.cell_center_y(k), 0.3f * float(k), 0.5f});
  CellFeatures s = compute_cell_features_cpu(slope, g);
  EXPECT_NEAR(s.at(5, 10, kHeightAboveLocalGround), 0.9f, 1e-5f);  // 3 cells above the lowest
  EXPECT_NEAR(s.at(5, 0, kHeightAboveLocalGround), 0.0f, 1e-6f);
  // The sloped ground: on a plane every opposite pair means the centre's height, so the slope
  // is at 0 (the window-minimum features put it 0.9 m up); at the grid's edge the cell pairs
  // with itself. The hedge top stands above the pairs that cross it; ground beside it is 0.
  EXPECT_NEAR(s.at(5, 10, kHeightAboveSlopedGround), 0.0f, 1e-5f);
  EXPECT_NEAR(s.at(5, 0, kHeightAboveSlopedGround), 0.0f, 1e-6f);
  EXPECT_NEAR(f.at(10, 10, kHeightAboveSlopedGround), 0.6f, 1e-5f);
  EXPECT_NEAR(f.at(9, 9, kHeightAboveSlopedGround), 0.6f, 1e-5f);
  EXPECT_NEAR(f.at(3, 3, kHeightAboveSlopedGround), 0.0f, 1e-6f);
  EXPECT_NEAR(f.at(8, 8, kHeightAboveSlopedGround), 0.0f, 1e-6f);
}

TEST(CellFeatures, HeightCapLeavesOutPointsHighAboveTheCellsLowest) {
  // A cell with ground at -1.7 m and a canopy at +1 m (2.7 m above): with a 2 m cap only the
  // ground counts, as if the canopy were not there; a cell of canopy alone keeps its points.
  GridSpec g{10.0f, 0.5f};
  io::PointCloud ground = {{1.1f, 1.1f, -1.7f, 0.3f}, {1.2f, 1.2f, -1.68f, 0.3f}};
  io::PointCloud both = ground;
  both.push_back({1.15f, 1.1f, 1.0f, 0.9f});
  both.push_back({1.15f, 1.2f, 1.1f, 0.9f});
  both.push_back({-2.1f, -2.1f, 1.0f, 0.9f});  // canopy alone elsewhere
  both.push_back({-2.2f, -2.1f, 1.5f, 0.9f});
  g.height_cap_m = 2.0f;
  const std::vector<float> scale(size_t(g.cells_per_side() * g.cells_per_side()), 0.5f);
  CellFeatures capped = compute_cell_features_cpu(both, g, scale);  // count_ratio finite
  ground.push_back({-2.1f, -2.1f, 1.0f, 0.9f});
  ground.push_back({-2.2f, -2.1f, 1.5f, 0.9f});
  CellFeatures without = compute_cell_features_cpu(ground, g, scale);
  ASSERT_EQ(capped.values.size(), without.values.size());
  for (size_t i = 0; i < capped.values.size(); ++i)  // bit for bit (NaN-safe)
    ASSERT_EQ(std::bit_cast<uint32_t>(capped.values[i]), std::bit_cast<uint32_t>(without.values[i]))
        << "value " << i;
  EXPECT_EQ(capped.dropped_points, 0u);  // left out of the features, not dropped from the grid
  const int64_t cell = cell_index(g, 1.1f, 1.1f);
  EXPECT_EQ(capped.values[size_t(cell) * kCellFeatureCount + kCount], 2.0f);
  g.height_cap_m = INFINITY;  // no cap: the canopy counts
  EXPECT_EQ(compute_cell_features_cpu(both, g).values[size_t(cell) * kCellFeatureCount + kCount],
            4.0f);
  g.height_cap_m = 0.0f;
  EXPECT_THROW(compute_cell_features_cpu(both, g), std::invalid_argument);
  g.height_cap_m = NAN;
  EXPECT_THROW(compute_cell_features_cpu(both, g), std::invalid_argument);
}

TEST(CellFeatures, PointsBeyondTheVerticalExtentAreDropped) {
  GridSpec g{10.0f, 0.5f};
  io::PointCloud c = {{1.0f, 1.0f, -1.0f, 0},
                      {1.0f, 1.0f, 2048.0f, 0},
                      {1.0f, 1.0f, -3000.0f, 0},
                      {1.0f, 1.0f, 2047.0f, 0}};
  CellFeatures f = compute_cell_features_cpu(c, g);
  EXPECT_EQ(f.dropped_points, 2u);
  const int64_t cell = cell_index(g, 1.0f, 1.0f);
  EXPECT_EQ(f.values[size_t(cell) * kCellFeatureCount + kCount], 2.0f);
  EXPECT_NEAR(f.values[size_t(cell) * kCellFeatureCount + kHeightRange], 2048.0f, 1e-3f);
}

// The CPU path split over a pool (points binned by parts, cells by rows): the same features bit
// for bit as without one, for several pool sizes, with and without the height cap, on a fresh
// random cloud each run; the scratch reused across sizes and scans.
TEST(CellFeaturesCpu, ThePartsOfAPoolGiveTheSameFeatures) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  const io::PointCloud cloud = random_cloud(20000, 11.0f, seed);
  CellFeatureScratch scratch;
  for (float cap : {std::numeric_limits<float>::infinity(), 0.5f}) {
    GridSpec g{20.0f, 0.5f};
    g.height_cap_m = cap;
    const CellFeatures want = compute_cell_features_cpu(cloud, g);
    for (int threads : {1, 2, 3, 7}) {
      WorkerPool pool(threads);
      CellFeatures got;
      compute_cell_features_cpu(cloud, g, {}, scratch, got, &pool);
      EXPECT_EQ(got.dropped_points, want.dropped_points) << threads << " threads";
      ASSERT_EQ(got.values.size(), want.values.size());
      EXPECT_EQ(std::memcmp(got.values.data(), want.values.data(), want.values.size() * 4), 0)
          << threads << " threads, cap " << cap;
    }
  }
}

TEST(CellFeatures, BadGridsAreRefused) {
  io::PointCloud c = random_cloud(10, 5, 1);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{5.0f, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{300.0f, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{50.0f, 0.05f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{NAN, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.5f, -0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.1f, 2.5f}),
               std::invalid_argument);  // 25 cells
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.5f, NAN}), std::invalid_argument);
}

// Every Vulkan test runs both moment paths: Int64 (lavapipe has shaderInt64 and
// shaderFloat64) and Int32Pairs (what a device without them runs).
class CellFeaturesVulkan : public test::VulkanTest,
                           public ::testing::WithParamInterface<MomentPath> {
 protected:
  void SetUp() override {
    test::VulkanTest::SetUp();
    if (!IsSkipped() && GetParam() == MomentPath::Int64 && !ctx().info().int64_float64)
      GTEST_SKIP() << "the device has no shaderInt64 + shaderFloat64 (or VKTERRAIN_NO_INT64=1)";
  }
};

TEST_P(CellFeaturesVulkan, MatchesCpuOnRandomClouds) {
  struct Case {
    size_t n;
    GridSpec g;
    float extent;
  };
  // Ground windows of 3 (default), 15 and 24 cells (the most), 2 and 0.
  for (const Case& k : {Case{20000, {20.0f, 0.5f}, 12.0f}, Case{3001, {10.0f, 0.1f}, 6.0f},
                        Case{30000, {12.0f, 0.1f, 2.4f}, 7.0f}, Case{50000, {37.0f, 0.7f}, 20.0f},
                        Case{8000, {15.0f, 0.3f, 0.1f}, 9.0f}, Case{1, {10.0f, 0.5f}, 1.0f}}) {
    io::PointCloud c = random_cloud(k.n, k.extent, uint32_t(k.n));
    CellFeaturePass pass(ctx(), k.g, c.size(), GetParam());
    pass.features().fill_bytes(0xff);  // NaN poison: an unwritten feature fails
    pass.run(c);
    SCOPED_TRACE("n = " + std::to_string(k.n));
    expect_equivalent(pass.download(), compute_cell_features_cpu(c, k.g));
  }
}

TEST_P(CellFeaturesVulkan, PassIsReusableAcrossScans) {
  GridSpec g{24.0f, 0.4f};
  CellFeaturePass pass(ctx(), g, 30000, GetParam());
  for (uint32_t seed : {3u, 4u, 5u}) {
    io::PointCloud c = random_cloud(10000 + seed * 3000, 14.0f, seed);
    pass.features().fill_bytes(0xff);
    pass.run(c);
    expect_equivalent(pass.download(), compute_cell_features_cpu(c, g));
  }
  EXPECT_THROW(pass.upload(random_cloud(30001, 1.0f, 9)), std::invalid_argument);
}

// Each feature of `pass` on `c` has the CPU reference's bits (poisoned first).
void expect_bits(CellFeaturePass& pass, const io::PointCloud& c, const char* what) {
  CellFeatures ref = compute_cell_features_cpu(c, pass.grid());
  pass.features().fill_bytes(0xff);
  pass.run(c);
  CellFeatures got = pass.download();
  ASSERT_EQ(got.dropped_points, ref.dropped_points) << what;
  for (size_t i = 0; i < ref.values.size(); ++i)
    ASSERT_EQ(std::bit_cast<uint32_t>(got.values[i]), std::bit_cast<uint32_t>(ref.values[i]))
        << what << ": element " << i << ", " << got.values[i] << " vs " << ref.values[i];
}

const GridSpec kBitsGrid{30.0f, 0.4f, 2.0f};

// Random and smooth patches, shuffled between runs: the order of the points never matters.
io::PointCloud mixed_cloud() {
  io::PointCloud c = random_cloud(40000, 17.0f, 21);
  io::PointCloud s = smooth_cloud(20000, 14.0f, 22);
  c.insert(c.end(), s.begin(), s.end());
  c.push_back({0.3f, 0.3f, 2048.5f, 0.0f});  // beyond the vertical extent: dropped
  return c;
}

// 15,000 points in each of four cells at heights up to +-2040 m: sums that need every word of
// the pairs (sum Z^2 ~ 2^76), one cell all high (positive sums), one all low, two mixed.
io::PointCloud large_sums_cloud() {
  std::mt19937 rng(31);
  std::uniform_real_distribution<float> off(-0.15f, 0.15f), z(-2000.0f, 2000.0f),
      up(1500.0f, 2040.0f);
  io::PointCloud c(60000);
  for (size_t i = 0; i < c.size(); ++i) {
    int k = int(i % 4), row = k < 2 ? 10 : 40, col = k % 2 ? 12 : 50;
    float h = k == 0 ? up(rng) : k == 3 ? -up(rng) : z(rng);
    c[i] = {kBitsGrid.cell_center_x(row) + off(rng), kBitsGrid.cell_center_y(col) + off(rng), h,
            0.0f};
  }
  return c;
}

void expect_bit_for_bit(Context& ctx, MomentPath path) {
  io::PointCloud c = mixed_cloud();
  CellFeaturePass pass(ctx, kBitsGrid, c.size(), path);
  EXPECT_EQ(pass.moment_path(), path);
  std::mt19937 rng(23);
  for (int round = 0; round < 2; ++round) {
    expect_bits(pass, c, round ? "shuffled" : "mixed");
    std::shuffle(c.begin(), c.end(), rng);
  }
  expect_bits(pass, large_sums_cloud(), "large sums");
}

TEST_P(CellFeaturesVulkan, TooManyPointsAreRefused) {
  EXPECT_THROW(CellFeaturePass(ctx(), GridSpec{10.0f, 0.5f}, size_t(1) << 24, GetParam()),
               std::invalid_argument);
}

TEST_P(CellFeaturesVulkan, ConvenienceAndEmptyCloud) {
  GridSpec g{10.0f, 0.5f};
  io::PointCloud c = random_cloud(4000, 6.0f, 77);
  expect_equivalent(compute_cell_features_vulkan(ctx(), c, g, nullptr, GetParam()),
                    compute_cell_features_cpu(c, g));
  io::PointCloud outside = {{50.0f, 0.0f, 0.0f, 0.0f}};
  CellFeatures f = compute_cell_features_vulkan(ctx(), outside, g, nullptr, GetParam());
  EXPECT_EQ(f.dropped_points, 1u);
  for (float v : f.values) ASSERT_EQ(v, 0.0f);
}

TEST_P(CellFeaturesVulkan, ResolvesTheMomentPath) {
  CellFeaturePass pass(ctx(), GridSpec{10.0f, 0.5f}, 10, GetParam());
  EXPECT_EQ(pass.moment_path(), GetParam());
  DeviceInfo no64;
  EXPECT_EQ(resolve_moment_path(MomentPath::Auto, no64), MomentPath::Int32Pairs);
  no64.int64_float64 = true;
  EXPECT_EQ(resolve_moment_path(MomentPath::Auto, no64), MomentPath::Int64);
}

TEST_P(CellFeaturesVulkan, BitForBitInAnyOrderAndWithLargeSums) {
  expect_bit_for_bit(ctx(), GetParam());
}

// The height cap (canopy points high above the ground of their cell left out) and scans with
// and without remission on one pass: its recorded list follows the remission flag, and the
// remission features are NaN with the CPU's bits where the scan has none.
TEST_P(CellFeaturesVulkan, HeightCapAndRemissionBitForBit) {
  GridSpec g = kBitsGrid;
  g.height_cap_m = 0.6f;  // the random cloud's bumps reach 1.5 m above its ground
  io::PointCloud c = mixed_cloud();
  io::PointCloud bare = c;
  for (auto& p : bare) p.intensity = 0.0f;
  bare[3].intensity = NAN;
  io::PointCloud wild = c;  // remission outside 0..1, infinite and NaN: clamped, NaN as 0
  for (size_t i = 0; i < wild.size(); i += 7) wild[i].intensity = float(i % 5) - 2.0f;
  wild[1].intensity = INFINITY;
  wild[2].intensity = NAN;
  CellFeaturePass pass(ctx(), g, c.size(), GetParam());
  expect_bits(pass, c, "capped");
  expect_bits(pass, bare, "capped, no remission");
  expect_bits(pass, wild, "capped, remission out of range");
  CellFeatures f = pass.download();
  size_t capped = 0;
  for (size_t k = 0; k < f.values.size(); k += size_t(f.features)) capped += size_t(f.values[k]);
  EXPECT_LT(capped + f.dropped_points, c.size());  // some points were left out by the cap
  GridSpec open = kBitsGrid;
  CellFeaturePass uncapped(ctx(), open, c.size(), GetParam());
  expect_bits(uncapped, bare, "no remission");
  expect_bits(uncapped, c, "remission again");
}

// count_ratio (count x the host's per-scan count scale) on fresh random scale tables (the seed
// is printed), one pass reused: a table, another table, none (NaN: no known sensor), a table
// again. Every feature has the CPU's bits (poisoned first); a table of the wrong size is refused.
TEST_P(CellFeaturesVulkan, CountRatioBitForBitWithFreshScaleTables) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> scale(1e-3f, 4.0f);
  const GridSpec g = kBitsGrid;
  const size_t cells = size_t(g.cells_per_side()) * size_t(g.cells_per_side());
  io::PointCloud c = mixed_cloud();
  CellFeaturePass pass(ctx(), g, c.size(), GetParam());
  auto check = [&](std::span<const float> table, const char* what) {
    CellFeatures ref = compute_cell_features_cpu(c, g, table);
    pass.features().fill_bytes(0xff);
    pass.run(c, nullptr, table);
    CellFeatures got = pass.download();
    size_t occupied = 0;
    for (size_t i = 0; i < ref.values.size(); ++i)
      ASSERT_EQ(std::bit_cast<uint32_t>(got.values[i]), std::bit_cast<uint32_t>(ref.values[i]))
          << what << ": element " << i << ", " << got.values[i] << " vs " << ref.values[i];
    for (size_t k = 0; k < cells; ++k) {
      const float* cell = &ref.values[k * size_t(ref.features)];
      if (cell[kCount] == 0.0f) continue;
      ++occupied;
      if (table.empty())
        EXPECT_TRUE(std::isnan(cell[kCountRatio])) << what;
      else
        EXPECT_EQ(cell[kCountRatio], cell[kCount] * table[k]) << what;
    }
    EXPECT_GT(occupied, 100u) << what;
  };
  for (int round = 0; round < 2; ++round) {
    std::vector<float> table(cells);
    for (float& v : table) v = scale(rng);
    check(table, round ? "another table" : "a table");
  }
  check({}, "no table");
  std::vector<float> again(cells, 0.25f);
  check(again, "a table again");
  std::vector<float> short_table(cells - 1, 1.0f);
  EXPECT_THROW(pass.upload(c, short_table), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, g, short_table), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(MomentPaths, CellFeaturesVulkan,
                         ::testing::Values(MomentPath::Int64, MomentPath::Int32Pairs),
                         [](const auto& p) {
                           return p.param == MomentPath::Int64 ? "Int64" : "Int32Pairs";
                         });

// The int32-pair path's occupied-cell list, asked for on lavapipe (which has int64;
// VKTERRAIN_NO_INT64=1 is tested through the CLI).
class CellFeaturesInt32Pairs : public test::VulkanTest {};

// The occupied-cell list of the int32-pair path (cell_features_bin_scan_i32 lists the occupied
// cells; cell_features_i32 and cell_features_step_i32 run over the list only, by indirect
// dispatch) on fresh random clouds each run (the seed is printed): mostly empty cells, single
// points, a few points, dense cells on both sides of the 1/n table's end (4095, 4096, 4097 and
// 6000 points), the grid's corners and edges, a cloud that occupies no cell and one point. Every
// feature has the CPU's bits (poisoned first), and the pass is reused with fewer cells than
// before (stale list entries must not be read).
TEST_F(CellFeaturesInt32Pairs, OccupiedCellListOnFreshRandomClouds) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  const GridSpec g{16.0f, 0.5f, 1.0f};  // 32 x 32 cells
  const int n = g.cells_per_side();
  std::uniform_real_distribution<float> off(-0.249f, 0.249f), z(-3.0f, 3.0f), u(0.0f, 1.0f);
  std::uniform_int_distribution<int> cell(0, n - 1);
  auto at = [&](int row, int col, float h) {
    return io::Point{g.cell_center_x(row) + off(rng), g.cell_center_y(col) + off(rng), h, 0.0f};
  };
  io::PointCloud c;
  for (int k = 0; k < 40; ++k) c.push_back(at(cell(rng), cell(rng), z(rng)));  // single points
  for (int k = 0; k < 10; ++k) {                                               // a few points
    int row = cell(rng), col = cell(rng), m = 2 + int(u(rng) * 6);
    for (int j = 0; j < m; ++j) c.push_back(at(row, col, z(rng) * 0.1f));
  }
  for (int m : {4095, 4096, 4097, 6000}) {  // dense, around the table's end
    int row = cell(rng), col = cell(rng);
    float base = z(rng);
    for (int j = 0; j < m; ++j) c.push_back(at(row, col, base + 0.2f * off(rng)));
  }
  for (int row : {0, n - 1})  // corners and edges
    for (int col : {0, n / 2, n - 1}) c.push_back(at(row, col, z(rng)));
  CellFeaturePass pass(ctx(), g, c.size() + 10, MomentPath::Int32Pairs);
  for (int round = 0; round < 2; ++round) {
    std::shuffle(c.begin(), c.end(), rng);
    expect_bits(pass, c, round ? "shuffled" : "random cells");
  }
  io::PointCloud fewer(c.begin(), c.begin() + long(c.size() / 50));
  expect_bits(pass, fewer, "fewer cells");
  expect_bits(pass, io::PointCloud{{100.0f, 0.0f, 0.0f, 0.0f}}, "no cell");
  expect_bits(pass, io::PointCloud{at(3, 4, 1.25f)}, "one point");
}

}  // namespace
}  // namespace vkt::grid
