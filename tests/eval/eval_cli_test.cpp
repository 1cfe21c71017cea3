// SPDX-License-Identifier: Apache-2.0
// `vkterrain eval` on hand-made grids: the segmentation scores (IoU, rough recall, obstacle
// precision, isolated obstacles kept) in the text and in --json, beside the confusion.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::eval {
namespace {

// The 4 x 4 grid of tests/eval/evaluate_test.cpp (HandGrid), figures counted by hand there.
constexpr uint8_t R = 0, H = 1, O = 2, U = 3, I = 255;
const std::vector<uint8_t> kTruth = {O, R, R, O, R, R, H, H, O, O, H, U, R, H, I, O};
const std::vector<uint8_t> kLabels = {O, R, H, R, R, R, H, O, O, R, H, U, R, H, R, O};

std::string write_grids(const std::string& dir) {
  io::write_npy<uint8_t>(dir + "/truth.npy", kTruth, {4, 4});
  io::write_npy<uint8_t>(dir + "/labels.npy", kLabels, {4, 4});
  return "eval --truth " + dir + "/truth.npy --labels " + dir + "/labels.npy --cell 4";
}

TEST(EvalCli, SegmentationScoresInJson) {
  const std::string args = write_grids(test::temp_dir("eval_cli_json"));
  auto r = test::run_vkterrain(args + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["iou"]["road"].get<double>(), 4.0 / 7.0);
  EXPECT_DOUBLE_EQ(j["iou"]["rough"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(j["iou"]["obstacle"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j["mean_iou"].get<double>(), (4.0 / 7.0 + 0.6 + 0.5) / 3.0);
  EXPECT_DOUBLE_EQ(j["rough_recall"].get<double>(), 0.75);
  EXPECT_DOUBLE_EQ(j["obstacle_precision"].get<double>(), 0.75);
  EXPECT_EQ(j["isolated_obstacles"]["cells"], 3u);
  EXPECT_EQ(j["isolated_obstacles"]["kept"], 2u);
  EXPECT_DOUBLE_EQ(j["isolated_obstacle_recall"].get<double>(), 2.0 / 3.0);
  // what eval reported before is still there
  EXPECT_DOUBLE_EQ(j["obstacle_recall"].get<double>(), 0.6);
  EXPECT_EQ(j["ignored_cells"], 1u);
  EXPECT_EQ(j["confusion"][0][0], 4u);
}

TEST(EvalCli, SegmentationScoresInText) {
  const std::string args = write_grids(test::temp_dir("eval_cli_text"));
  auto r = test::run_vkterrain(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| truth \\ label |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("IoU road 57.1 %, rough 60.0 %, obstacle 50.0 %, mean 55.7 %; rough "
                       "recall 75.0 %, obstacle precision 75.0 %\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("isolated obstacles (truth obstacle cells without an obstacle "
                       "neighbour) kept 2 of 3 (66.7 %)\n"),
            std::string::npos)
      << r.out;
}

}  // namespace
}  // namespace vkt::eval
