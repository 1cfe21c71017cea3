// SPDX-License-Identifier: Apache-2.0
// Point-level ground scores (host/eval/ground_eval.h), cell scores with ignored truth cells,
// and `vkterrain truth` / `vkterrain eval --points --point-labels` end to end, on small files
// made here and on the SemanticKITTI dev scans when ../shared is there.
#include "host/eval/ground_eval.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "host/eval/evaluate.h"
#include "host/eval/label_truth.h"
#include "host/grid/class_model.h"
#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::eval {
namespace {

TEST(GroundEval, CountsEveryPointOnce) {
  grid::GridSpec g{10.0f, 1.0f};
  // labels: cell (0,0) road, (0,1) obstacle, (0,2) rough, the rest unknown
  std::vector<uint8_t> labels(100, grid::kUnknown);
  labels[0] = grid::kRoad, labels[1] = grid::kObstacle, labels[2] = grid::kRough;
  io::PointCloud p = {{g.cell_center_x(0), g.cell_center_y(0), -1.7f, 0},  // road, ground: TP
                      {g.cell_center_x(0), g.cell_center_y(0), 0.0f, 0},   // road, car: FP
                      {g.cell_center_x(0), g.cell_center_y(1), -1.7f, 0},  // obstacle, road: FN
                      {g.cell_center_x(0), g.cell_center_y(1), 0.0f, 0},   // obstacle, car: TN
                      {g.cell_center_x(0), g.cell_center_y(2), -1.7f, 0},  // rough, terrain: TP
                      {g.cell_center_x(0), g.cell_center_y(2), -1.7f, 0},  // unlabeled
                      {40.0f, 0.0f, -1.7f, 0}};                            // outside
  std::vector<uint8_t> ids = {9, 1, 11, 13, 17, 0, 9};
  auto mask = ground_mask_from_labels(p, labels, g);
  EXPECT_EQ(mask, (std::vector<uint8_t>{1, 1, 0, 0, 1, 1, kOutsideGrid}));
  GroundEvaluation e = evaluate_ground(ids, mask);
  EXPECT_EQ(e.true_positive, 2u);
  EXPECT_EQ(e.false_positive, 1u);
  EXPECT_EQ(e.false_negative, 1u);
  EXPECT_EQ(e.true_negative, 1u);
  EXPECT_EQ(e.unlabeled, 1u);
  EXPECT_EQ(e.outside_grid, 1u);
  EXPECT_DOUBLE_EQ(e.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(e.recall, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(e.f1, 2.0 / 3.0);
  // another method's mask on the same points: the outside point stays out through in_grid
  std::vector<uint8_t> other = {1, 0, 1, 0, 1, 1, 1};
  GroundEvaluation o = evaluate_ground(ids, other, mask);
  EXPECT_EQ(o.true_positive, 3u);
  EXPECT_EQ(o.false_positive, 0u);
  EXPECT_EQ(o.outside_grid, 1u);
  EXPECT_DOUBLE_EQ(o.f1, 1.0);
  auto j = o.to_json();
  EXPECT_DOUBLE_EQ(j["ground_f1"].get<double>(), 1.0);
  EXPECT_THROW(evaluate_ground(ids, std::span<const uint8_t>(other).first(3)),
               std::invalid_argument);
  EXPECT_THROW(ground_mask_from_labels(p, std::span<const uint8_t>(labels).first(99), g),
               std::invalid_argument);
  GroundEvaluation none = evaluate_ground({}, {});
  EXPECT_TRUE(std::isnan(none.f1));
  EXPECT_TRUE(none.to_json()["ground_f1"].is_null());
}

TEST(GroundEval, IgnoredTruthCellsAreLeftOut) {
  std::vector<uint8_t> truth = {0, 2, kIgnoredTruth, 1}, labels = {0, 0, 2, 1};
  Evaluation e = evaluate_labels(truth, labels);
  EXPECT_EQ(e.cells, 3u);
  EXPECT_EQ(e.ignored_cells, 1u);
  EXPECT_DOUBLE_EQ(e.obstacle_recall, 0.0);
  EXPECT_TRUE(std::isnan(e.precision[2]));  // no cell labelled obstacle outside the ignored one
  EXPECT_DOUBLE_EQ(e.accuracy, 2.0 / 3.0);
  EXPECT_EQ(e.to_json()["ignored_cells"], 1);
  labels[2] = kIgnoredTruth;  // a label is never 255
  EXPECT_THROW(evaluate_labels(truth, labels), std::invalid_argument);
}

// A tiny labelled scan on disk: road ahead, a car at 6 m, a tree's canopy overhead.
struct TinyScan {
  std::string dir, scan, label, npy;
  explicit TinyScan(const std::string& name) : dir(test::temp_dir(name)) {
    io::PointCloud p;
    std::vector<uint32_t> raw;
    for (int i = 0; i < 400; ++i) {
      float x = 2.0f + 0.05f * float(i % 200), y = -3.0f + 0.03f * float(i / 2);
      p.push_back({x, y, -1.73f + 0.002f * float(i % 5), 0.3f});
      raw.push_back(i % 3 ? 40 : 72 | (3u << 16));
    }
    for (int i = 0; i < 60; ++i) {
      p.push_back({6.0f + 0.02f * float(i % 10), 1.0f + 0.05f * float(i / 10),
                   -1.5f + 0.02f * float(i), 0.1f});
      raw.push_back(i % 2 ? 10 : 252);
    }
    for (int i = 0; i < 30; ++i) {
      p.push_back({3.0f + 0.1f * float(i), 2.0f, 1.5f, 0.2f});
      raw.push_back(70);
    }
    scan = dir + "/scan.bin";
    io::write_point_cloud(scan, p);
    label = dir + "/scan.label";
    std::vector<uint8_t> bytes;
    for (uint32_t w : raw)
      for (int k = 0; k < 4; ++k) bytes.push_back(uint8_t(w >> (8 * k)));
    io::write_file_bytes(label, bytes);
  }
};

TEST(GroundEvalCli, TruthThenEvalWithPointLabels) {
  TinyScan s("ground_cli");
  auto r = test::run_vkterrain("truth --points " + s.scan + " --point-labels " + s.label +
                               " --grid-size 20 --out " + s.dir + "/truth.npy --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto tj = nlohmann::json::parse(r.out);
  EXPECT_GT(tj["cells"]["road"].get<int>(), 0);
  EXPECT_GT(tj["cells"]["obstacle"].get<int>(), 0);
  EXPECT_GT(tj["cells"]["ignored"].get<int>(), 0);  // canopy-only cells
  EXPECT_EQ(tj["ignored_value"], 255);
  r = test::run_vkterrain("classify " + s.scan +
                          " --grid-size 20 --backend cpu --model sim --out " + s.dir + "/o");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_vkterrain("eval --labels " + s.dir + "/o/labels.npy --points " + s.scan +
                          " --point-labels " + s.label + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"ground_precision", "ground_recall", "ground_f1", "recall", "precision",
                        "ignored_cells", "obstacle_recall", "drivable_recall"})
    EXPECT_TRUE(j.contains(k)) << k << " in " << r.out;
  // --picture: truth | labels side by side (ignored truth cells drawn as unknown); it needs
  // --labels, and a path it cannot write is one error line
  r = test::run_vkterrain("eval --labels " + s.dir + "/o/labels.npy --points " + s.scan +
                          " --point-labels " + s.label + " --picture " + s.dir + "/cmp.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<uint8_t> png = io::read_file_bytes(s.dir + "/cmp.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(std::string(png.begin() + 1, png.begin() + 4), "PNG");
  auto nopic =
      test::run_vkterrain("eval --ground-mask " + s.dir + "/o/labels.npy --points " + s.scan +
                          " --point-labels " + s.label + " --picture " + s.dir + "/x.png");
  EXPECT_NE(nopic.exit_code, 0);
  EXPECT_EQ(test::lines(nopic.err).size(), 1u) << nopic.err;
  auto badpath =
      test::run_vkterrain("eval --labels " + s.dir + "/o/labels.npy --points " + s.scan +
                          " --point-labels " + s.label + " --picture /no/such/dir/cmp.png");
  EXPECT_NE(badpath.exit_code, 0);
  EXPECT_EQ(test::lines(badpath.err).size(), 1u) << badpath.err;
  // the same with the truth file given: identical cell scores
  auto r2 = test::run_vkterrain("eval --labels " + s.dir + "/o/labels.npy --truth " + s.dir +
                                "/truth.npy --points " + s.scan + " --point-labels " + s.label +
                                " --json");
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  auto j2 = nlohmann::json::parse(r2.out);
  EXPECT_EQ(j["confusion"], j2["confusion"]);
  EXPECT_EQ(j["ground_f1"], j2["ground_f1"]);
  // a per-point mask (another method's): all ground -> recall 1
  std::vector<uint8_t> all(490, 1);
  io::write_npy<uint8_t>(s.dir + "/mask.npy", all, {490});
  r = test::run_vkterrain("eval --ground-mask " + s.dir + "/mask.npy --grid-size 20 --points " +
                          s.scan + " --point-labels " + s.label + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["ground_recall"].get<double>(), 1.0);
  EXPECT_LT(j["ground_precision"].get<double>(), 1.0);
}

TEST(GroundEvalCli, BadInputIsOneLine) {
  TinyScan s("ground_cli_bad");
  std::vector<uint8_t> short_label(40, 0);
  io::write_file_bytes(s.dir + "/short.label", short_label);
  std::vector<uint8_t> mask(3, 1);
  io::write_npy<uint8_t>(s.dir + "/mask.npy", mask, {3});
  std::vector<uint8_t> truth(4, 9);
  io::write_npy<uint8_t>(s.dir + "/t.npy", truth, {2, 2});
  const std::string pts = " --points " + s.scan;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"truth" + pts + " --point-labels " + s.dir + "/short.label --out " + s.dir + "/t.npy",
       "short.label: 10 labels for a scan of 490 points"},
      {"truth" + pts + " --point-labels " + s.dir + "/missing.label --out " + s.dir + "/t.npy",
       "missing.label"},
      {"truth" + pts + " --point-labels " + s.label + " --cell 0 --out " + s.dir + "/t.npy",
       "cell"},
      {"truth" + pts + " --out " + s.dir + "/t.npy", "--point-labels"},
      {"eval --ground-mask " + s.dir + "/mask.npy --grid-size 20" + pts + " --point-labels " +
           s.label,
       "mask.npy: expected 490"},
      {"eval --ground-mask " + s.dir + "/mask.npy", "--ground-mask needs --points"},
      {"eval --labels " + s.dir + "/t.npy --truth " + s.dir + "/t.npy", "t.npy: class id 9"},
      {"eval --labels " + s.dir + "/mask.npy" + pts, "--points and --point-labels go together"},
      {"truth" + pts + " --point-labels " + s.label + " --rule v3 --out " + s.dir + "/t.npy",
       "--rule: v3 not in {v1,v2}"},
      {"truth" + pts + " --point-labels " + s.label + " --rule --out " + s.dir + "/t.npy",
       "--rule"},
      {"eval --labels " + s.dir + "/t.npy" + pts + " --point-labels " + s.label + " --rule V2",
       "--rule: V2 not in {v1,v2}"},
      {"eval --labels " + s.dir + "/t.npy --truth " + s.dir + "/t.npy --rule v1",
       "--rule makes the truth from --point-labels: not with --truth"},
  };
  for (const auto& [args, what] : cases) {
    auto r = test::run_vkterrain(args);
    EXPECT_NE(r.exit_code, 0) << args;
    auto l = test::lines(r.err);
    ASSERT_EQ(l.size(), 1u) << args << "\n" << r.err;
    EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find(what), std::string::npos) << args << "\n" << l[0];
  }
}

// `truth --rule v1` is issue 16's rule; the default is v2, and on this scan (ground at the
// sensor level) both give the same cells. The summary line and the JSON name the rule.
TEST(GroundEvalCli, TruthRuleOption) {
  TinyScan s("ground_cli_rule");
  const std::string base =
      "truth --points " + s.scan + " --point-labels " + s.label + " --grid-size 20 --out " + s.dir;
  auto v2 = test::run_vkterrain(base + "/v2.npy --json");
  auto v1 = test::run_vkterrain(base + "/v1.npy --rule v1 --json");
  ASSERT_EQ(v2.exit_code, 0) << v2.err;
  ASSERT_EQ(v1.exit_code, 0) << v1.err;
  auto j2 = nlohmann::json::parse(v2.out), j1 = nlohmann::json::parse(v1.out);
  EXPECT_EQ(j2["rule"], "v2");
  EXPECT_EQ(j1["rule"], "v1");
  EXPECT_EQ(j1["cells"], j2["cells"]);
  auto text = test::run_vkterrain(base + "/t.npy --rule v1");
  EXPECT_NE(text.out.find("rule v1: obstacle points at z <= 0.27 m"), std::string::npos)
      << text.out;
  text = test::run_vkterrain(base + "/t.npy");
  EXPECT_NE(text.out.find("rule v2: obstacle points up to 2.00 m above the local ground"),
            std::string::npos)
      << text.out;
  std::vector<uint8_t> unknown(40 * 40, grid::kUnknown);
  io::write_npy<uint8_t>(s.dir + "/labels.npy", unknown, {40, 40});
  auto e = test::run_vkterrain("eval --labels " + s.dir + "/labels.npy --points " + s.scan +
                               " --point-labels " + s.label + " --rule v1 --json");
  ASSERT_EQ(e.exit_code, 0) << e.err;
  EXPECT_EQ(nlohmann::json::parse(e.out)["truth_rule"], "v1");
}

// Truth rule v2 of `vkterrain truth` cell for cell against its plain NumPy implementation
// (tests/eval/truth_rule_v2.py) on three real scans of ../shared (skipped without them or
// without NumPy): a highway through fields, a country road, a suburb.
TEST(GroundEvalCli, TruthRuleV2EqualsTheNumpyReferenceOnRealScans) {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  const std::string root = src ? src : ".";
  const std::string seqs = root + "/../shared/data/real/semantickitti/sequences";
  std::string args;
  for (const char* scan : {"01/%s/000000", "04/%s/000005", "08/%s/000000"}) {
    char bin[64], label[64];
    std::snprintf(bin, sizeof bin, scan, "velodyne");
    std::snprintf(label, sizeof label, scan, "labels");
    const std::string b = seqs + "/" + bin + ".bin", l = seqs + "/" + label + ".label";
    if (!std::filesystem::exists(b) || !std::filesystem::exists(l))
      GTEST_SKIP() << b << " or its labels are absent (real scans live in ../shared)";
    args += " " + b + " " + l;
  }
  if (std::system("/usr/bin/python3 -c 'import numpy' 2>/dev/null") != 0)
    GTEST_SKIP() << "/usr/bin/python3 cannot import numpy (Debian package python3-numpy)";
  const std::string cmd = "/usr/bin/python3 " + root + "/tests/eval/truth_rule_v2.py --vkterrain " +
                          test::bin_dir() + "/vkterrain" + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  const int rc = pclose(pipe);
  EXPECT_EQ(rc, 0) << out;
  size_t equal = 0;
  for (const auto& line : test::lines(out)) equal += line.find(": equal (") != std::string::npos;
  EXPECT_EQ(equal, 3u) << out;
}

}  // namespace
}  // namespace vkt::eval
