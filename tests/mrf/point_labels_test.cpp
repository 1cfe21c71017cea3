// SPDX-License-Identifier: Apache-2.0
// Per-point labels (host/mrf/point_labels.h): the definition on hand-placed points, the Vulkan
// pass bit for bit against the CPU reference on fresh random scans, and the classifier option.
// Shaders exercised against their CPU reference here (PointLabelsVulkan.*): point_labels_min,
// point_labels_ground and point_labels.
#include <bit>
#include <cmath>
#include <cstdio>
#include <random>

#include "host/common/worker_pool.h"
#include "host/grid/class_model.h"
#include "host/mrf/point_labels.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

grid::GridSpec small_grid() {
  grid::GridSpec g;
  g.size_m = 10.0f;  // 20 x 20 cells of 0.5 m
  return g;
}

// The centre of cell (row, col) at height z.
io::Point at(const grid::GridSpec& g, int row, int col, float z) {
  return {g.cell_center_x(row), g.cell_center_y(col), z, 0.0f};
}

TEST(PointLabels, DefinitionOnHandPlacedPoints) {
  const grid::GridSpec g = small_grid();
  const int n = g.cells_per_side();
  std::vector<uint8_t> cells(size_t(n) * n, kPointOverhead);  // unknown everywhere
  cells[5 * n + 5] = 0;                                       // a road cell
  cells[5 * n + 6] = 2;                                       // an obstacle beside it
  cells[5 * n + 7] = 2;                                       // a car body two cells away
  cells[15 * n + 15] = 2;                                     // an obstacle far from ground
  cells[12 * n + 10] = 0;                                     // a slope: road at 0 m ...
  cells[12 * n + 12] = 1;                                     // ... rough at 0.2 m ...
  cells[12 * n + 11] = 2;                                     // ... an obstacle between them
  std::vector<io::Point> p = {
      at(g, 5, 5, 0.0f),     // road, at its ground level
      at(g, 5, 5, 0.2f),     // road cell, inside the 0.25 m band: still road
      at(g, 5, 5, 0.4f),     // road cell, above the band: obstacle
      at(g, 5, 5, 2.5f),     // more than 2 m above the ground: overhead
      at(g, 5, 6, 0.08f),    // obstacle cell's lowest, 0.08 m over the surface: its ground level
      at(g, 5, 6, 0.15f),    // within the 0.1 m foot band of that level: rough ground
      at(g, 5, 6, 0.9f),     // the obstacle itself
      at(g, 5, 7, 0.5f),     // lowest return 0.5 m over the surface (no ground seen): obstacle
      at(g, 15, 15, 0.0f),   // an obstacle cell with no ground cell in its window: obstacle
      at(g, 15, 15, 2.2f),   // ... 2.2 m above its own lowest point: overhead
      at(g, 6, 5, -0.05f),   // unknown cell beside the road, below its level: rough ground
      at(g, 12, 10, 0.0f),   // the slope's road
      at(g, 12, 12, 0.2f),   // the slope's rough cell
      at(g, 12, 11, 0.14f),  // 0.04 m over the mean of the two (0.1 m): ground level, rough
      {NAN, 0.0f, 0.0f, 0},  // invalid
      {0.0f, 0.0f, INFINITY, 0}, {6.0f, 0.0f, 0.0f, 0},  // outside the grid
      {0.0f, 0.0f, 3000.0f, 0},                          // outside its vertical extent
  };
  PointLabelOutput out;
  point_labels_cpu(p, cells, g, {}, out);
  const std::vector<uint8_t> want = {0, 0, 2, 3, 1, 1, 2, 2, 2, 3, 1, 0, 1, 1, 255, 255, 4, 4};
  EXPECT_EQ(out.labels, want);
  EXPECT_NEAR(out.ground_height[5 * n + 6], 0.08f, 1e-6);   // its own lowest return
  EXPECT_FLOAT_EQ(out.ground_height[5 * n + 7], 0.0f);      // the surface: the road's level
  EXPECT_NEAR(out.ground_height[6 * n + 5], -0.05f, 1e-6);  // its own lower point (2^-20 m)
  EXPECT_NEAR(out.ground_height[12 * n + 11], 0.14f, 1e-6);
  EXPECT_TRUE(std::isnan(out.ground_height[15 * n + 15]));
  // The surface is the window's mean, not its lowest: 0.35 m over the slope's lowest cell,
  // 0.25 m over the mean (beyond the 0.2 m tolerance): the level is the mean, 0.1 m.
  p = {at(g, 12, 10, 0.0f), at(g, 12, 12, 0.2f), at(g, 12, 11, 0.35f)};
  point_labels_cpu(p, cells, g, {}, out);
  EXPECT_EQ(out.labels, (std::vector<uint8_t>{0, 1, 2}));
  EXPECT_NEAR(out.ground_height[12 * n + 11], 0.1f, 1e-6);
  // Surface window 0: an obstacle cell has no road/rough cell in its window, no reference.
  PointLabelOptions o;
  o.surface_window_cells = 0;
  point_labels_cpu(p, cells, g, o, out);
  EXPECT_TRUE(std::isnan(out.ground_height[12 * n + 11]));
}

TEST(PointLabels, BadOptionsAndSizesThrow) {
  PointLabelOutput out;
  std::vector<uint8_t> cells(7);
  EXPECT_THROW(point_labels_cpu({}, cells, small_grid(), {}, out), std::invalid_argument);
  PointLabelOptions o;
  o.ground_window_cells = 25;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.foot_band_m = NAN;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.overhead_m = 1001.0f;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.surface_window_cells = kMaxSurfaceWindowCells + 1;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.foot_tolerance_m = -0.1f;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// Points over the grid and beyond it, at heights that put points on every band edge, a few
// invalid, some at |z| near 2048 m (the integer comparisons' extremes); random cell labels.
std::vector<io::Point> random_points(std::mt19937& rng, size_t count, const grid::GridSpec& g) {
  const float half = g.half_extent();
  std::uniform_real_distribution<float> xy(-1.1f * half, 1.1f * half), z(-1.0f, 3.0f);
  std::uniform_int_distribution<int> kind(0, 99), step(-3, 3);
  std::vector<io::Point> p(count);
  for (auto& q : p) {
    q = {xy(rng), xy(rng), z(rng), 0.0f};
    const int k = kind(rng);
    if (k < 20)
      q.z = float(std::lround(q.z * 20.0f)) / 20.0f + float(step(rng)) * 9.5367431640625e-7f;
    if (k == 20) q.x = NAN;
    if (k == 21) q.z = -INFINITY;
    if (k == 22) q.z = 2047.9f;
    if (k == 23) q.z = -2047.9f;
  }
  return p;
}

// The reference's separable windows against the definition's direct loops (no device needed):
// fresh random scans, random cell labels with runs of one class (so that windows hold many
// ground cells or none), |z| near 2048 m (the surface clamp's fallback), every window size.
TEST(PointLabels, SeparableWindowsEqualTheDefinition) {
  const uint32_t seed = std::random_device{}();
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  grid::GridSpec g;
  g.size_m = 20.0f;  // 40 x 40 cells
  const int n = g.cells_per_side();
  for (PointLabelOptions o : {PointLabelOptions{}, PointLabelOptions{0, 0.0f, 0.0f, 0.0f, 0, 0.0f},
                              PointLabelOptions{5, 0.3f, 0.1f, 1.0f, 4, 0.2f},
                              PointLabelOptions{24, 900.0f, 900.0f, 999.0f, 1, 900.0f},
                              PointLabelOptions{2, 0.25f, 0.08f, 2.0f, 3, 0.1f}}) {
    SCOPED_TRACE(o.ground_window_cells * 10 + o.surface_window_cells);
    for (int run : {1, 7}) {
      const auto points = random_points(rng, 12000, g);
      std::vector<uint8_t> cells(size_t(n) * n);
      for (size_t k = 0; k < cells.size(); ++k)
        cells[k] = k % run == 0 ? uint8_t(rng() % 4) : cells[k - 1];
      PointLabelOutput direct, separable;
      point_labels_cpu_direct(points, cells, g, o, direct);
      point_labels_cpu(points, cells, g, o, separable);
      ASSERT_EQ(direct.labels, separable.labels);
      for (size_t k = 0; k < direct.ground_height.size(); ++k)
        ASSERT_EQ(std::bit_cast<uint32_t>(direct.ground_height[k]),
                  std::bit_cast<uint32_t>(separable.ground_height[k]))
            << k;
    }
  }
}

// The reference split over a worker pool (by point ranges: per-part lowest z per cell, merged)
// gives the labels and layer of one part, for every number of parts: fresh random scans, point
// counts that do not divide evenly, NaN and outside points among them.
TEST(PointLabels, WorkerPoolPartsEqualOnePart) {
  const uint32_t seed = std::random_device{}();
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  grid::GridSpec g;
  g.size_m = 20.0f;
  const int n = g.cells_per_side();
  for (int threads : {2, 3, 5}) {
    WorkerPool pool(threads);
    PointLabelOutput parts;  // reused across scans, as the classifier reuses it
    for (size_t count : {size_t(12001), size_t(7), size_t(0)}) {
      SCOPED_TRACE(threads * 100000 + int(count));
      const auto points = random_points(rng, count, g);
      std::vector<uint8_t> cells(size_t(n) * n);
      for (auto& c : cells) c = uint8_t(rng() % 4);
      PointLabelOutput one;
      point_labels_cpu(points, cells, g, {}, one);
      point_labels_cpu(points, cells, g, {}, parts, &pool);
      ASSERT_EQ(one.labels, parts.labels);
      for (size_t k = 0; k < one.ground_height.size(); ++k)
        ASSERT_EQ(std::bit_cast<uint32_t>(one.ground_height[k]),
                  std::bit_cast<uint32_t>(parts.ground_height[k]))
            << k;
    }
  }
}

class PointLabelsVulkan : public vkt::test::VulkanTest {};

TEST_F(PointLabelsVulkan, EqualsTheCpuOnFreshRandomScans) {
  const uint32_t seed = std::random_device{}();
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  grid::GridSpec g;
  g.size_m = 20.0f;
  const int n = g.cells_per_side();
  PointLabelOptions o;
  PointLabelPass pass(ctx(), g, o, 20000);
  std::uniform_int_distribution<int> cls(0, 3);
  for (size_t count : {size_t(20000), size_t(4097), size_t(5), size_t(0)}) {
    SCOPED_TRACE(count);
    auto points = random_points(rng, count, g);
    std::vector<uint8_t> cells(size_t(n) * n);
    for (auto& c : cells) c = uint8_t(cls(rng));
    std::vector<uint32_t> wide(cells.begin(), cells.end());
    Buffer<uint32_t> labels(ctx(), std::span<const uint32_t>(wide));
    pass.upload(points);
    CommandList list(ctx());
    list.begin();
    pass.record(list, labels);
    list.end();
    list.run();
    PointLabelOutput gpu, cpu;
    pass.download(gpu);
    point_labels_cpu(points, cells, g, o, cpu);
    ASSERT_EQ(gpu.labels, cpu.labels);
    ASSERT_EQ(gpu.ground_height.size(), cpu.ground_height.size());
    for (size_t k = 0; k < cpu.ground_height.size(); ++k)
      ASSERT_TRUE(std::bit_cast<uint32_t>(gpu.ground_height[k]) ==
                  std::bit_cast<uint32_t>(cpu.ground_height[k]))
          << k;
  }
}

// use_points(): the pass reads points another pass uploaded (the classifier's cell-feature
// buffer) instead of its own; the same labels as the CPU, and upload() after it takes the pass's
// own buffer again.
TEST_F(PointLabelsVulkan, PointsOfAnotherBufferEqualTheCpu) {
  const uint32_t seed = std::random_device{}();
  std::printf("seed %u\n", seed);
  std::mt19937 rng(seed);
  grid::GridSpec g;
  g.size_m = 20.0f;
  const int n = g.cells_per_side();
  PointLabelPass pass(ctx(), g, {}, 9000);
  for (bool shared : {true, false, true}) {
    SCOPED_TRACE(shared);
    const auto points = random_points(rng, shared ? 9000 : 3001, g);
    std::vector<uint8_t> cells(size_t(n) * n);
    for (auto& c : cells) c = uint8_t(rng() % 4);
    std::vector<uint32_t> wide(cells.begin(), cells.end());
    Buffer<uint32_t> labels(ctx(), std::span<const uint32_t>(wide));
    Buffer<io::Point> other(ctx(), std::span<const io::Point>(points));
    if (shared)
      pass.use_points(other, points.size());
    else
      pass.upload(points);
    CommandList list(ctx());
    list.begin();
    pass.record(list, labels);
    list.end();
    list.run();
    PointLabelOutput gpu, cpu;
    pass.download(gpu);
    point_labels_cpu(points, cells, g, {}, cpu);
    ASSERT_EQ(gpu.labels, cpu.labels);
    for (size_t k = 0; k < cpu.ground_height.size(); ++k)
      ASSERT_EQ(std::bit_cast<uint32_t>(gpu.ground_height[k]),
                std::bit_cast<uint32_t>(cpu.ground_height[k]))
          << k;
  }
  Buffer<io::Point> small(ctx(), 10);
  EXPECT_THROW(pass.use_points(small, 11), std::invalid_argument);
  EXPECT_THROW(pass.use_points(small, 9001), std::invalid_argument);
}

TEST_F(PointLabelsVulkan, OtherWindowsAndBandsEqualTheCpu) {
  std::mt19937 rng(std::random_device{}());
  const grid::GridSpec g = small_grid();
  const int n = g.cells_per_side();
  auto points = random_points(rng, 3000, g);
  std::vector<uint8_t> cells(size_t(n) * n);
  for (auto& c : cells) c = uint8_t(rng() % 4);
  for (PointLabelOptions o : {PointLabelOptions{0, 0.0f, 0.0f, 0.0f, 0, 0.0f},
                              PointLabelOptions{5, 0.3f, 0.1f, 1.0f, 4, 0.2f},
                              PointLabelOptions{24, 900.0f, 900.0f, 999.0f, 1, 900.0f}}) {
    PointLabelOutput gpu, cpu;
    point_labels_vulkan(ctx(), points, cells, g, o, gpu);
    point_labels_cpu(points, cells, g, o, cpu);
    ASSERT_EQ(gpu.labels, cpu.labels) << o.ground_window_cells;
    for (size_t k = 0; k < cpu.ground_height.size(); ++k)
      ASSERT_EQ(std::bit_cast<uint32_t>(gpu.ground_height[k]),
                std::bit_cast<uint32_t>(cpu.ground_height[k]))
          << k;
  }
}

// The classifier's option on both backends: the same point labels (its cell labels are equal
// already), one per input point, the points above the model's max_z included.
TEST_F(PointLabelsVulkan, ClassifierLabelsEveryInputPointOnBothBackends) {
  sim::ScanSimOptions so;
  so.scene = "urban";
  so.seed = 7;
  so.grid.size_m = 40.0f;
  auto s = sim::simulate_scan(so);
  ClassifierOptions o;
  o.grid.size_m = 40.0f;
  o.max_points = s.points.size() + 10;
  o.point_labels = true;
  // The built-in model bins the input unchanged (the pass reads the features' points); with a
  // max_z filter the pass uploads the input itself. The CPU side on the default pool.
  auto model = grid::ClassModel::builtin();
  for (float max_z : {INFINITY, 0.5f}) {
    SCOPED_TRACE(max_z);
    model.max_z = max_z;
    o.cpu_threads = 0;
    TerrainClassifier cpu(nullptr, model, o), gpu(&ctx(), model, o);
    for (int scan = 0; scan < 2; ++scan) {
      std::span<const io::Point> pts(s.points.data(), s.points.size() - size_t(scan) * 1000);
      const auto& a = cpu.classify(pts);
      std::vector<uint8_t> cells(a.labels.begin(), a.labels.end()),
          labels(a.point_labels.begin(), a.point_labels.end());
      const auto& b = gpu.classify(pts);
      ASSERT_EQ(std::vector<uint8_t>(b.labels.begin(), b.labels.end()), cells);
      ASSERT_EQ(labels.size(), pts.size());
      ASSERT_EQ(std::vector<uint8_t>(b.point_labels.begin(), b.point_labels.end()), labels);
      PointLabelOutput ref;
      point_labels_cpu(pts, cells, o.grid, o.point_label, ref);
      ASSERT_EQ(ref.labels, labels);
    }
  }
}

}  // namespace
}  // namespace vkt::mrf
