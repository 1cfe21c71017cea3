// SPDX-License-Identifier: Apache-2.0
// Cell scores of a label grid against the truth (host/eval/evaluate.h).
#include "host/eval/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace vkt::eval {
namespace {

TEST(Evaluate, CountsAndRejectsBadInput) {
  std::vector<uint8_t> truth = {0, 0, 1, 2, 2, 3}, labels = {0, 1, 1, 2, 0, 3};
  Evaluation e = evaluate_labels(truth, labels);
  EXPECT_EQ(e.confusion[0][1], 1u);
  EXPECT_EQ(e.confusion[2][0], 1u);
  EXPECT_DOUBLE_EQ(e.drivable_recall, 1.0);
  EXPECT_DOUBLE_EQ(e.obstacle_recall, 0.5);
  EXPECT_DOUBLE_EQ(e.recall[0], 0.5);
  EXPECT_DOUBLE_EQ(e.precision[0], 0.5);
  auto j = e.to_json();
  EXPECT_TRUE(j.contains("confusion") && j.contains("recall") && j.contains("precision"));
  std::vector<uint8_t> short_labels = {0};
  EXPECT_THROW(evaluate_labels(truth, short_labels), std::invalid_argument);
  labels[0] = 9;
  EXPECT_THROW(evaluate_labels(truth, labels), std::invalid_argument);
}

// Cells without points (unknown in truth and labels) are trivially right; the accuracy people
// read counts only the observed ones, and the table says how many were left out.
TEST(Evaluate, AccuracyOverObservedCellsLeavesOutCellsWithoutPoints) {
  std::vector<uint8_t> truth = {0, 1, 2, 3, 3, 3, 3, 0}, labels = {0, 0, 2, 3, 3, 3, 2, 3};
  Evaluation e = evaluate_labels(truth, labels);
  EXPECT_EQ(e.unknown_cells, 3u);
  EXPECT_EQ(e.observed_cells, 5u);
  EXPECT_DOUBLE_EQ(e.observed_accuracy, 2.0 / 5.0);  // road and obstacle right, 3 wrong
  EXPECT_DOUBLE_EQ(e.accuracy, 5.0 / 8.0);
  EXPECT_NE(e.table().find("accuracy 40.0 % over the 5 observed cells"), std::string::npos)
      << e.table();
  EXPECT_NE(e.table().find("3 of 8 cells have no points"), std::string::npos) << e.table();
  EXPECT_EQ(e.to_json()["observed_cells"], 5u);
}

// A 4 x 4 grid whose every figure is counted by hand (R road, H rough, O obstacle, U unknown,
// I ignored):
//   truth  O R R O    labels  O R H R
//          R R H H            R R H O
//          O O H U            O R H U
//          R H I O            R H R O
// road: TP 4, FP 2 ((0,3), (2,1)), FN 1 ((0,2)): IoU 4/7 (the ignored cell's road label does
// not count); rough: TP 3, FP 1, FN 1: 3/5; obstacle: TP 3, FP 1 ((1,3)), FN 2: 1/2. Isolated
// truth obstacles: (0,0), (0,3) and (3,3) ((2,0) and (2,1) touch); (0,3) is labelled road: 2 of 3
// kept. Rough recall 3/4, obstacle precision 3/4.
struct HandGrid {
  static constexpr uint8_t R = 0, H = 1, O = 2, U = 3, I = 255;
  std::vector<uint8_t> truth = {O, R, R, O, R, R, H, H, O, O, H, U, R, H, I, O};
  std::vector<uint8_t> labels = {O, R, H, R, R, R, H, O, O, R, H, U, R, H, R, O};
};

TEST(Segmentation, IouIsolatedObstaclesAndNamedRatiosOfAHandCountedGrid) {
  HandGrid g;
  Evaluation e = evaluate_labels(g.truth, g.labels);
  SegmentationScores s = segmentation_scores(e, g.truth, g.labels, 4, 4);
  EXPECT_DOUBLE_EQ(s.iou[0], 4.0 / 7.0);
  EXPECT_DOUBLE_EQ(s.iou[1], 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(s.iou[2], 0.5);
  EXPECT_DOUBLE_EQ(s.mean_iou, (4.0 / 7.0 + 3.0 / 5.0 + 0.5) / 3.0);
  EXPECT_DOUBLE_EQ(s.rough_recall, 0.75);
  EXPECT_DOUBLE_EQ(s.obstacle_precision, 0.75);
  EXPECT_EQ(s.isolated_obstacles, 3u);
  EXPECT_EQ(s.isolated_kept, 2u);
  EXPECT_DOUBLE_EQ(s.isolated_obstacle_recall, 2.0 / 3.0);
  auto j = s.to_json();
  EXPECT_DOUBLE_EQ(j["iou"]["rough"].get<double>(), 0.6);
  EXPECT_EQ(j["isolated_obstacles"]["cells"], 3u);
  EXPECT_EQ(j["isolated_obstacles"]["kept"], 2u);
  EXPECT_NE(s.summary().find("IoU road 57.1 %, rough 60.0 %, obstacle 50.0 %, mean 55.7 %; "
                             "rough recall 75.0 %, obstacle precision 75.0 %"),
            std::string::npos)
      << s.summary();
  EXPECT_NE(s.summary().find("kept 2 of 3 (66.7 %)"), std::string::npos) << s.summary();
}

// A diagonal neighbour is a neighbour; the grid's edge is no obstacle; a class that neither
// truth nor labels hold has no IoU and stays out of the mean; no truth obstacle: no recall.
TEST(Segmentation, NeighboursEdgesAndUndefinedScores) {
  const std::vector<uint8_t> truth = {2, 0, 0, 0, 2, 0, 0, 0, 2}, diagonal_labels(9, 2);
  Evaluation e = evaluate_labels(truth, diagonal_labels);
  EXPECT_EQ(segmentation_scores(e, truth, diagonal_labels, 3, 3).isolated_obstacles, 0u);
  const std::vector<uint8_t> corners = {2, 0, 2, 0, 0, 0, 2, 0, 2}, road(9, 0);
  e = evaluate_labels(corners, corners);
  SegmentationScores s = segmentation_scores(e, corners, corners, 3, 3);
  EXPECT_EQ(s.isolated_obstacles, 4u);
  EXPECT_EQ(s.isolated_kept, 4u);
  EXPECT_TRUE(std::isnan(s.iou[1]));  // no rough anywhere
  EXPECT_DOUBLE_EQ(s.mean_iou, 1.0);  // road and obstacle, both exact
  EXPECT_TRUE(s.to_json()["iou"]["rough"].is_null());
  e = evaluate_labels(road, road);
  s = segmentation_scores(e, road, road, 3, 3);
  EXPECT_TRUE(std::isnan(s.isolated_obstacle_recall));
  EXPECT_TRUE(s.to_json()["isolated_obstacle_recall"].is_null());
  EXPECT_THROW(segmentation_scores(e, road, road, 2, 4), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::eval
