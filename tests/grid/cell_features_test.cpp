// Binning and cell features: definitions on hand-made cells, the documented orientation, and
// the Vulkan passes against the CPU reference (counts exact, features within 1e-5 relative).
// Shaders exercised against their CPU reference here: bin_points_count, bin_points_scan, bin_points_scatter, cell_features, cell_features_step.
#include "host/grid/cell_features.h"

#include <cmath>
#include <limits>
#include <random>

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

void expect_equivalent(const CellFeatures& got, const CellFeatures& ref) {
  ASSERT_EQ(got.rows, ref.rows);
  ASSERT_EQ(got.cols, ref.cols);
  ASSERT_EQ(got.features, ref.features);
  ASSERT_EQ(got.values.size(), ref.values.size());
  EXPECT_EQ(got.dropped_points, ref.dropped_points);
  size_t occupied = 0;
  for (size_t i = 0; i < ref.values.size(); ++i) {
    int k = int(i % size_t(ref.features));
    float g = got.values[i], r = ref.values[i];
    ASSERT_FALSE(std::isnan(g)) << "element " << i;
    if (k == kCount) {
      ASSERT_EQ(g, r) << "count of cell " << i / size_t(ref.features);
      occupied += r > 0;
    } else {
      // 1e-5 relative, with a 1e-6 m floor for values that are zero up to rounding.
      ASSERT_LE(std::abs(g - r), 1e-5f * std::abs(r) + 1e-6f)
          << cell_feature_names()[size_t(k)] << " of cell " << i / size_t(ref.features) << ": " << g << " vs " << r;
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

TEST(CellFeatures, OrientationRowZeroAheadColZeroLeft) {
  GridSpec g{20.0f, 0.5f};
  ASSERT_EQ(g.cells_per_side(), 40);
  EXPECT_EQ(cell_index(g, 9.9f, 9.9f), 0);                  // ahead, left
  EXPECT_EQ(cell_index(g, 9.9f, -9.9f), 39);                // ahead, right
  EXPECT_EQ(cell_index(g, -9.9f, 9.9f), 39 * 40);           // behind, left
  EXPECT_EQ(cell_index(g, 0.1f, 0.1f), 19 * 40 + 19);       // just ahead-left of the sensor
  EXPECT_EQ(cell_index(g, 10.1f, 0.0f), -1);
  EXPECT_EQ(cell_index(g, std::nanf(""), 0.0f), -1);
  EXPECT_FLOAT_EQ(g.cell_center_x(0), 9.75f);
  EXPECT_FLOAT_EQ(g.cell_center_y(39), -9.75f);
}

TEST(CellFeatures, DefinitionsOnHandMadeCells) {
  GridSpec g{10.0f, 1.0f};
  io::PointCloud c;
  // Cell (0, 0): centre x 4.5, y 4.5. A 4 x 4 lattice on a tilted plane with a +-0.1 m checkerboard.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      float x = 4.125f + 0.25f * float(i), y = 4.125f + 0.25f * float(j);
      float bump = ((i + j) % 2 ? 0.1f : -0.1f);
      c.push_back({x, y, -2.0f + 0.2f * (x - 4.5f) + bump, 0.0f});
    }
  c.push_back({0.5f, 4.5f, -1.0f, 0}); // cell (4, 0): one point
  c.push_back({20.0f, 0.0f, 0.0f, 0}); // outside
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
                      at(5, 8, -1.8f),                     // ground 3 columns right: in the window
                      at(5, 9, -2.5f),                     // 4 columns right: outside it
                      at(2, 2, -1.9f),                     // 3 rows up, 3 columns left: corner of the window
                      at(0, 19, -1.0f)};                   // alone in the grid's corner
  CellFeatures f = compute_cell_features_cpu(c, g);
  EXPECT_FLOAT_EQ(f.at(5, 5, kHeightAboveGround), -0.4f - -1.9f);
  EXPECT_FLOAT_EQ(f.at(5, 8, kHeightAboveGround), -1.8f - -2.5f);  // (5, 9) is its neighbour
  EXPECT_FLOAT_EQ(f.at(5, 9, kHeightAboveGround), 0.0f);           // itself the lowest
  EXPECT_FLOAT_EQ(f.at(0, 19, kHeightAboveGround), 0.0f);          // one point: max = min
  EXPECT_FLOAT_EQ(f.at(2, 2, kHeightAboveGround), 0.0f);
  EXPECT_EQ(f.at(5, 6, kHeightAboveGround), 0.0f);                 // empty
  EXPECT_EQ(f.at(5, 5, kMaxStep), 0.0f);                           // no occupied 8-neighbour
  // The window is in metres: 0.5 m is one cell at 0.5 m, so (5, 5) sees only itself.
  g.ground_window_m = 0.5f;
  f = compute_cell_features_cpu(c, g);
  EXPECT_FLOAT_EQ(f.at(5, 5, kHeightAboveGround), 0.6f);
  EXPECT_FLOAT_EQ(f.at(5, 5, kHeightAboveGround), f.at(5, 5, kHeightRange));
}

TEST(CellFeatures, BadGridsAreRefused) {
  io::PointCloud c = random_cloud(10, 5, 1);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{5.0f, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{300.0f, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{50.0f, 0.05f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{NAN, 0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.5f, -0.5f}), std::invalid_argument);
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.1f, 2.5f}), std::invalid_argument);  // 25 cells
  EXPECT_THROW(compute_cell_features_cpu(c, GridSpec{20.0f, 0.5f, NAN}), std::invalid_argument);
}

class CellFeaturesVulkan : public test::VulkanTest {};

TEST_F(CellFeaturesVulkan, MatchesCpuOnRandomClouds) {
  struct Case { size_t n; GridSpec g; float extent; };
  // Ground windows of 3 (default), 15 and 24 cells (the most), 2 and 0.
  for (const Case& k : {Case{20000, {20.0f, 0.5f}, 12.0f}, Case{3001, {10.0f, 0.1f}, 6.0f},
                        Case{30000, {12.0f, 0.1f, 2.4f}, 7.0f}, Case{50000, {37.0f, 0.7f}, 20.0f},
                        Case{8000, {15.0f, 0.3f, 0.1f}, 9.0f}, Case{1, {10.0f, 0.5f}, 1.0f}}) {
    io::PointCloud c = random_cloud(k.n, k.extent, uint32_t(k.n));
    CellFeaturePass pass(ctx(), k.g, c.size());
    pass.features().fill_bytes(0xff);  // NaN poison: an unwritten feature fails
    pass.run(c);
    SCOPED_TRACE("n = " + std::to_string(k.n));
    expect_equivalent(pass.download(), compute_cell_features_cpu(c, k.g));
  }
}

TEST_F(CellFeaturesVulkan, PassIsReusableAcrossScans) {
  GridSpec g{24.0f, 0.4f};
  CellFeaturePass pass(ctx(), g, 30000);
  for (uint32_t seed : {3u, 4u, 5u}) {
    io::PointCloud c = random_cloud(10000 + seed * 3000, 14.0f, seed);
    pass.features().fill_bytes(0xff);
    pass.run(c);
    expect_equivalent(pass.download(), compute_cell_features_cpu(c, g));
  }
  EXPECT_THROW(pass.upload(random_cloud(30001, 1.0f, 9)), std::invalid_argument);
}

TEST_F(CellFeaturesVulkan, ConvenienceAndEmptyCloud) {
  GridSpec g{10.0f, 0.5f};
  io::PointCloud c = random_cloud(4000, 6.0f, 77);
  expect_equivalent(compute_cell_features_vulkan(ctx(), c, g), compute_cell_features_cpu(c, g));
  io::PointCloud outside = {{50.0f, 0.0f, 0.0f, 0.0f}};
  CellFeatures f = compute_cell_features_vulkan(ctx(), outside, g);
  EXPECT_EQ(f.dropped_points, 1u);
  for (float v : f.values) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace vkt::grid
