// SPDX-License-Identifier: Apache-2.0
// Truth from per-point labels, the scoring rules of host/eval/label_truth.h, cell by cell: v1
// (obstacle heights above the sensor-frame level) and v2 (above the local ground).
#include "host/eval/label_truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "host/common/random.h"
#include "host/grid/class_model.h"
#include "host/grid/train_recipe.h"
#include "host/io/point_labels.h"

namespace vkt::eval {
namespace {

using grid::GridSpec, grid::kRoad, grid::kRough, grid::kObstacle, grid::kUnknown;

// 10 m grid of 1 m cells (by default): the cell of row r, col c has its centre at x = 4.5 - r,
// y = 4.5 - c.
struct Builder {
  GridSpec g{10.0f, 1.0f};
  io::PointCloud points;
  std::vector<uint8_t> ids;
  void add(int row, int col, float z, uint8_t id, int times = 1) {
    for (int k = 0; k < times; ++k) {
      points.push_back({g.cell_center_x(row) + 0.01f * float(k % 7), g.cell_center_y(col), z, 0});
      ids.push_back(id);
    }
  }
  uint8_t at(const std::vector<uint8_t>& t, int row, int col) const {
    return t[size_t(row) * size_t(g.cells_per_side()) + size_t(col)];
  }
};

TruthRule v1_rule() {
  TruthRule r;
  r.version = TruthVersion::V1;
  return r;
}

TEST(LabelTruth, EveryBranchOfTheRule) {
  Builder b;
  b.add(0, 0, -1.7f, 9, 3);   // road points -> road
  b.add(0, 1, -1.7f, 17, 2);  // terrain -> rough
  b.add(0, 1, -1.7f, 11, 1);  //   (1 sidewalk: rough keeps the majority)
  b.add(0, 2, -1.7f, 10, 1);  // tie parking / other-ground -> road
  b.add(0, 2, -1.7f, 12, 1);
  b.add(1, 0, -1.7f, 9, 20);  // 2 low car points among many road points -> obstacle
  b.add(1, 0, 0.2f, 1, 2);
  b.add(1, 1, -1.7f, 9, 5);  // 1 low obstacle point -> still road
  b.add(1, 1, -1.0f, 15, 1);
  b.add(1, 2, -1.7f, 9, 5);  // vegetation above 0.27 m (overhead) -> road
  b.add(1, 2, 0.5f, 15, 9);
  b.add(2, 0, 3.0f, 13, 4);   // only overhead building points -> ignored
  b.add(2, 1, -1.7f, 0, 4);   // only unlabeled -> ignored
  b.add(2, 2, -1.0f, 18, 1);  // one pole point, nothing else -> ignored
  b.add(2, 3, 0.26f, 16, 2);  // trunk just below the limit -> obstacle
  b.add(2, 5, 0.28f, 16, 2);  // just above it (overhead) -> ignored
  b.add(2, 4, -1.7f, 0, 2);   // unlabeled + 2 low people points -> obstacle
  b.add(2, 4, -1.0f, 6, 2);
  auto t = truth_from_point_labels(b.points, b.ids, b.g, v1_rule());
  ASSERT_EQ(t.size(), 100u);
  EXPECT_EQ(b.at(t, 0, 0), kRoad);
  EXPECT_EQ(b.at(t, 0, 1), kRough);
  EXPECT_EQ(b.at(t, 0, 2), kRoad);
  EXPECT_EQ(b.at(t, 1, 0), kObstacle);
  EXPECT_EQ(b.at(t, 1, 1), kRoad);
  EXPECT_EQ(b.at(t, 1, 2), kRoad);
  EXPECT_EQ(b.at(t, 2, 0), kIgnored);
  EXPECT_EQ(b.at(t, 2, 1), kIgnored);
  EXPECT_EQ(b.at(t, 2, 2), kIgnored);
  EXPECT_EQ(b.at(t, 2, 3), kObstacle);
  EXPECT_EQ(b.at(t, 2, 4), kObstacle);
  EXPECT_EQ(b.at(t, 2, 5), kIgnored);
  EXPECT_EQ(b.at(t, 9, 9), kUnknown);  // no points
  size_t unknown = 0;
  for (uint8_t v : t) unknown += v == kUnknown;
  EXPECT_EQ(unknown, 100u - 12u);  // the 12 cells above
}

TEST(LabelTruth, SensorHeightMovesTheObstacleLimit) {
  Builder b;
  b.add(0, 0, 0.5f, 1, 2);  // 0.5 m in the sensor frame
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g, v1_rule()), 0, 0), kIgnored);
  TruthRule tall = v1_rule();
  tall.sensor_height_m = 1.4f;  // limit z <= 0.6 m
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g, tall), 0, 0), kObstacle);
  TruthRule three = v1_rule();
  three.min_obstacle_points = 3;
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g, three), 0, 0), kIgnored);
}

// v2: the obstacle limit is 2.0 m above the median ground of the 5 x 5 cells around, so on a
// hill 1 m above the sensor a 2.9 m bush counts (v1 called it overhead) and a 3.1 m one not.
TEST(LabelTruth, V2MeasuresObstacleHeightAboveTheLocalGround) {
  Builder b;
  b.add(5, 5, 1.0f, 17, 3);  // terrain 1 m up: local ground 1.0 for cols 3..7
  b.add(5, 6, 2.9f, 15, 2);  // vegetation 1.9 m above it
  b.add(5, 7, 3.1f, 15, 2);  // 2.1 m above it: overhead
  auto t = truth_from_point_labels(b.points, b.ids, b.g);
  EXPECT_EQ(b.at(t, 5, 5), kRough);
  EXPECT_EQ(b.at(t, 5, 6), kObstacle);
  EXPECT_EQ(b.at(t, 5, 7), kIgnored);
  auto t1 = truth_from_point_labels(b.points, b.ids, b.g, v1_rule());
  EXPECT_EQ(b.at(t1, 5, 6), kIgnored);  // v1: above z 0.27 m
}

// The median of an even count is the mean of the two middle values: ground 0, 1, 2 and 10 m
// around (5, 5) give 1.5 m, the limit 3.5 m exactly; a fifth ground point (5 m) makes it 2 m.
TEST(LabelTruth, V2LocalGroundIsTheMedianOfTheWindow) {
  auto cell = [](float obstacle_z, bool fifth) {
    Builder b;
    b.add(4, 4, 0.0f, 9);
    b.add(4, 6, 1.0f, 9);
    b.add(6, 4, 2.0f, 12);
    b.add(6, 6, 10.0f, 17);
    if (fifth) b.add(7, 7, 5.0f, 11);
    b.add(5, 5, obstacle_z, 1, 2);
    return b.at(truth_from_point_labels(b.points, b.ids, b.g), 5, 5);
  };
  EXPECT_EQ(cell(3.5f, false), kObstacle);
  EXPECT_EQ(cell(std::nextafter(3.5f, 4.0f), false), kIgnored);
  EXPECT_EQ(cell(3.9f, false), kIgnored);
  EXPECT_EQ(cell(3.9f, true), kObstacle);
  EXPECT_EQ(cell(4.1f, true), kIgnored);
}

// Without ground in the 5 x 5 cells the 21 x 21 ones give it; without any there, the sensor
// level (v1's limit, z <= 0.27 m); near ground wins over far ground. A 30 x 30 grid of 1 m cells.
TEST(LabelTruth, V2FallsBackToTheWideWindowThenToTheSensorLevel) {
  Builder b;
  b.g = GridSpec{30.0f, 1.0f};
  b.add(0, 0, 1.0f, 17, 2);    // terrain 1 m up in the corner
  b.add(0, 5, 2.5f, 13, 2);    // 5 cells away: far window, limit 3.0 -> obstacle
  b.add(0, 20, 0.2f, 14, 2);   // 20 cells away: no ground within 10 cells, limit 0.27
  b.add(0, 25, 0.3f, 14, 2);   //   -> obstacle at 0.2 m, overhead at 0.3 m
  b.add(11, 11, -2.0f, 9, 3);  // road 2 m down next to (10, 10): its limit 0.0 m
  b.add(18, 10, 5.0f, 17, 9);  // 8 cells away from it (far window only): not used
  b.add(10, 10, -0.1f, 18, 2);
  b.add(10, 12, 0.1f, 18, 2);  // also next to the road: above 0.0 m
  auto t = truth_from_point_labels(b.points, b.ids, b.g);
  EXPECT_EQ(b.at(t, 0, 5), kObstacle);
  EXPECT_EQ(b.at(t, 0, 20), kObstacle);
  EXPECT_EQ(b.at(t, 0, 25), kIgnored);
  EXPECT_EQ(b.at(t, 10, 10), kObstacle);
  EXPECT_EQ(b.at(t, 10, 12), kIgnored);
}

// Where all the ground lies at the sensor level (-1.73 m) the local ground is -1.73 m
// everywhere, and v2 gives v1's truth cell for cell (the same float limit: -1.73 + 2.0 =
// 2.0 - 1.73), whatever else the scene holds.
TEST(LabelTruth, V2EqualsV1WhenTheGroundIsAtTheSensorLevel) {
  Builder b;
  SplitMix64 rng(25);
  const uint8_t ids[] = {0, 1, 9, 11, 12, 15, 17, 18};
  for (int k = 0; k < 400; ++k) {
    const uint8_t id = ids[rng.next() % 8];
    const float z = is_ground(id) ? -1.73f : -1.7f + 0.01f * float(rng.next() % 300);
    b.add(int(rng.next() % 10), int(rng.next() % 10), z, id);
  }
  auto v2 = truth_from_point_labels(b.points, b.ids, b.g);
  EXPECT_EQ(v2, truth_from_point_labels(b.points, b.ids, b.g, v1_rule()));
  size_t obstacles = 0;
  for (uint8_t v : v2) obstacles += v == kObstacle;
  EXPECT_GT(obstacles, 5u);  // the limit was exercised
}

TEST(LabelTruth, MedianAsNumpyComputesIt) {
  std::vector<float> v;
  EXPECT_TRUE(std::isnan(median_of(v)));
  v = {3.0f};
  EXPECT_EQ(median_of(v), 3.0f);
  v = {5.0f, 1.0f, 3.0f};
  EXPECT_EQ(median_of(v), 3.0f);
  v = {4.0f, 1.0f, 3.0f, 2.0f};
  EXPECT_EQ(median_of(v), 2.5f);
  v = {0.1f, 0.2f};
  EXPECT_EQ(median_of(v), (0.1f + 0.2f) / 2.0f);  // rounded in float, as float32 NumPy does
  SplitMix64 rng(7);
  for (size_t n : {6u, 7u, 100u, 101u}) {
    std::vector<float> w(n);
    for (float& x : w) x = float(rng.next() % 1000) * 0.01f;
    std::vector<float> sorted = w;
    std::sort(sorted.begin(), sorted.end());
    const float expect = n % 2 ? sorted[n / 2] : (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0f;
    EXPECT_EQ(median_of(w), expect) << n;
  }
}

TEST(LabelTruth, RuleNames) {
  EXPECT_EQ(parse_truth_version("v1"), TruthVersion::V1);
  EXPECT_EQ(parse_truth_version("v2"), TruthVersion::V2);
  EXPECT_STREQ(truth_version_name(TruthVersion::V2), "v2");
  EXPECT_EQ(TruthRule{}.version, TruthVersion::V2);  // the rule we score with
  try {
    parse_truth_version("v3");
    ADD_FAILURE() << "v3 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'v3'"), std::string::npos) << e.what();
  }
}

// The level recipe's point filter (above the ground plane: recipes train in the ground frame)
// and the relative recipe's height cap (host/grid/train_recipe.cpp) repeat the truth's limit,
// since the onboard libraries do not use this area: they must stay equal.
TEST(LabelTruth, RecipesFilterAtTheTruthsLimits) {
  EXPECT_TRUE(grid::level_road_recipe().ground_frame);
  EXPECT_EQ(grid::level_road_recipe().max_z, TruthRule{}.obstacle_max_height_m);
  EXPECT_EQ(grid::relative_recipe().height_cap_m, TruthRule{}.obstacle_max_height_m);
}

TEST(LabelTruth, PointClassesAndSizeCheck) {
  for (uint8_t id : {9, 10, 11}) EXPECT_EQ(point_class(id), PointClass::GroundRoad);
  for (uint8_t id : {12, 17}) EXPECT_EQ(point_class(id), PointClass::GroundRough);
  for (uint8_t id : {1, 2, 3, 4, 5, 6, 7, 8, 13, 14, 15, 16, 18, 19})
    EXPECT_EQ(point_class(id), PointClass::Obstacle) << int(id);
  EXPECT_EQ(point_class(0), PointClass::Unlabeled);
  Builder b;
  b.add(0, 0, 0, 9);
  b.ids.push_back(9);
  EXPECT_THROW(truth_from_point_labels(b.points, b.ids, b.g), std::invalid_argument);
}

// The cell counts of SemanticKITTI dev scan 000001 at 100 m / 0.5 m by a rule, indexed road,
// rough, obstacle, unknown, ignored.
std::array<size_t, 5> dev_scan_counts(const TruthRule& rule) {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  const std::string dev = std::string(src ? src : ".") + "/../shared/data/real/semantickitti_dev";
  io::PointCloud p = io::read_point_cloud(dev + "/velodyne/000001.npy");
  auto ids = io::read_point_labels(dev + "/labels/000001.npy", p.size());
  auto t = truth_from_point_labels(p, ids, GridSpec{}, rule);
  std::array<size_t, 5> n{};
  for (uint8_t v : t) ++n[v == kIgnored ? 4 : v];
  return n;
}

bool have_dev_scan() {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  return std::filesystem::exists(std::string(src ? src : ".") +
                                 "/../shared/data/real/semantickitti_dev/labels/000001.npy");
}

// Rule v1 on a real labelled scan (../shared, skipped without it), as `vkterrain truth` printed
// it when the rule was written (host/grid/README.md "Truth from labels").
TEST(LabelTruth, DevScanCounts) {
  if (!have_dev_scan())
    GTEST_SKIP() << "../shared/data/real/semantickitti_dev is absent (real scans live in "
                    "../shared, outside the repository)";
  EXPECT_EQ(dev_scan_counts(v1_rule()), (std::array<size_t, 5>{3084, 3245, 1650, 30353, 1668}));
}

// Rule v2 on the same scan: the counts that `vkterrain truth` and the NumPy reference
// (tests/eval/truth_rule_v2.py) both gave when v2 was written; 2,037 obstacle-point cells took
// their ground from the 5 x 5 cells, 870 from the 21 x 21 cells, 17 the sensor level.
TEST(LabelTruth, DevScanCountsV2) {
  if (!have_dev_scan())
    GTEST_SKIP() << "../shared/data/real/semantickitti_dev is absent (real scans live in "
                    "../shared, outside the repository)";
  EXPECT_EQ(dev_scan_counts(TruthRule{}), (std::array<size_t, 5>{3080, 3300, 1496, 30353, 1771}));
}

}  // namespace
}  // namespace vkt::eval
