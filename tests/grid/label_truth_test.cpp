// Truth from per-point labels, the scoring rule of host/grid/label_truth.h, cell by cell.
#include "host/grid/label_truth.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "host/grid/class_model.h"
#include "host/io/point_labels.h"

namespace vkt::grid {
namespace {

// 10 m grid of 1 m cells: the cell of row r, col c has its centre at x = 4.5 - r, y = 4.5 - c.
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
  auto t = truth_from_point_labels(b.points, b.ids, b.g);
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
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g), 0, 0), kIgnored);
  TruthRule tall;
  tall.sensor_height_m = 1.4f;  // limit z <= 0.6 m
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g, tall), 0, 0), kObstacle);
  TruthRule three;
  three.min_obstacle_points = 3;
  EXPECT_EQ(b.at(truth_from_point_labels(b.points, b.ids, b.g, three), 0, 0), kIgnored);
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

// The rule on a real labelled scan (../shared, skipped without it): the cell counts of
// SemanticKITTI dev scan 000001 at 100 m / 0.5 m, as `vkterrain truth` printed them when the
// rule was written (host/grid/README.md "Truth from labels").
TEST(LabelTruth, DevScanCounts) {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  const std::string dev = std::string(src ? src : ".") + "/../shared/data/real/semantickitti_dev";
  if (!std::filesystem::exists(dev + "/labels/000001.npy"))
    GTEST_SKIP() << dev << " is absent (real scans live in ../shared, outside the repository)";
  io::PointCloud p = io::read_point_cloud(dev + "/velodyne/000001.npy");
  auto ids = io::read_point_labels(dev + "/labels/000001.npy", p.size());
  auto t = truth_from_point_labels(p, ids, GridSpec{});
  size_t n[5] = {};
  for (uint8_t v : t) ++n[v == kIgnored ? 4 : v];
  EXPECT_EQ(n[kRoad], 3084u);
  EXPECT_EQ(n[kRough], 3245u);
  EXPECT_EQ(n[kObstacle], 1650u);
  EXPECT_EQ(n[kUnknown], 30353u);
  EXPECT_EQ(n[4], 1668u);
}

}  // namespace
}  // namespace vkt::grid
