// Cell scores of a label grid against the truth (host/eval/evaluate.h).
#include "host/eval/evaluate.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace vkt::eval
