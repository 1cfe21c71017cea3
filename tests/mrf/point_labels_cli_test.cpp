// SPDX-License-Identifier: Apache-2.0
// `vkterrain classify --point-labels --layers` and `vkterrain eval --predicted-points` as a
// user runs them: the files, their sizes and the one-line errors.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

struct Scan {
  std::string dir, scan;
  size_t points = 0;
};

// A small simulated scan (40 m grid) and its classification with point labels and layers.
const Scan& classified() {
  static Scan s = [] {
    Scan r;
    r.dir = test::temp_dir("point_labels_cli");
    auto sim = test::run_vkterrain("simulate scan --scene urban --seed 3 --grid-size 40 --out " +
                                   r.dir + "/sim");
    EXPECT_EQ(sim.exit_code, 0) << sim.err;
    r.scan = r.dir + "/sim/scan.bin";
    r.points = io::read_point_cloud(r.scan).size();
    auto c = test::run_vkterrain("classify " + r.scan + " --grid-size 40 --backend cpu --out " +
                                 r.dir + "/out --point-labels --layers --point-picture " + r.dir +
                                 "/points.png --json");
    EXPECT_EQ(c.exit_code, 0) << c.err;
    return r;
  }();
  return s;
}

TEST(PointLabelsCli, ClassifyWritesPointLabelsAndLayers) {
  const Scan& s = classified();
  std::vector<size_t> shape;
  auto labels = io::read_npy_as<uint8_t>(s.dir + "/out/point_labels.npy", &shape);
  ASSERT_EQ(shape, std::vector<size_t>{s.points});
  size_t ground = 0;
  for (uint8_t l : labels) {
    ASSERT_TRUE(l <= 4 || l == 255) << int(l);
    ground += l <= 1;
  }
  EXPECT_GT(ground, s.points / 4);  // a street scene: most returns are ground
  auto count = io::read_npy_as<int32_t>(s.dir + "/out/point_count.npy", &shape);
  ASSERT_EQ(shape, (std::vector<size_t>{80, 80}));
  size_t in_grid = 0;
  for (int32_t c : count) in_grid += size_t(c);
  size_t labelled_in_grid = 0;
  for (uint8_t l : labels) labelled_in_grid += l <= 3;
  EXPECT_EQ(in_grid, labelled_in_grid);
  auto ground_h = io::read_npy_as<float>(s.dir + "/out/ground_height.npy", &shape);
  auto max_h = io::read_npy_as<float>(s.dir + "/out/max_height.npy", &shape);
  for (size_t k = 0; k < count.size(); ++k) {
    EXPECT_EQ(std::isnan(max_h[k]), count[k] == 0) << k;
    if (count[k] && !std::isnan(ground_h[k])) {
      EXPECT_LE(ground_h[k], max_h[k] + 1e-6f) << k;
    }
  }
  std::ifstream yaml(s.dir + "/out/map.yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), {});
  for (const char* f : {"ground_height.npy", "max_height.npy", "point_count.npy", "posterior.npy"})
    EXPECT_NE(text.find(f), std::string::npos) << f;
  // posterior.npy: three fractions of the 32 sweeps per cell adding to 1, NaN where unknown.
  auto cells = io::read_npy_as<uint8_t>(s.dir + "/out/labels.npy", &shape);
  auto post = io::read_npy_as<float>(s.dir + "/out/posterior.npy", &shape);
  ASSERT_EQ(shape, (std::vector<size_t>{80, 80, 3}));
  size_t sampled = 0;
  for (size_t k = 0; k < cells.size(); ++k) {
    if (cells[k] == 3) {
      EXPECT_TRUE(std::isnan(post[3 * k])) << k;
      continue;
    }
    ++sampled;
    EXPECT_FLOAT_EQ(post[3 * k] + post[3 * k + 1] + post[3 * k + 2], 1.0f) << k;
    for (int l = 0; l < 3; ++l) {
      const float c = post[3 * k + l] * 32.0f;
      EXPECT_EQ(c, std::round(c)) << "not a count of 32 sweeps: " << post[3 * k + l];
    }
  }
  EXPECT_GT(sampled, 100u);
  EXPECT_GT(std::filesystem::file_size(s.dir + "/points.png"), 1000u);
}

// Every point labelled ground truth (learning id 9, road) or obstacle (1, car) by height: the
// eval's counts must add up to the points and its JSON carry the confusion.
TEST(PointLabelsCli, EvalScoresPredictedPoints) {
  const Scan& s = classified();
  const auto cloud = io::read_point_cloud(s.scan);
  std::vector<uint8_t> ids(cloud.size());
  for (size_t i = 0; i < ids.size(); ++i) ids[i] = cloud[i].z < -1.5f ? 9 : 1;
  io::write_npy<uint8_t>(s.dir + "/ids.npy", ids, {ids.size()});
  auto r =
      test::run_vkterrain("eval --predicted-points " + s.dir + "/out/point_labels.npy " +
                          "--points " + s.scan + " --point-labels " + s.dir + "/ids.npy --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("ground_f1"));
  uint64_t total = 0;
  for (const auto& row : j["point_confusion"]["counts"])
    for (const auto& c : row) total += c.get<uint64_t>();
  EXPECT_EQ(total, cloud.size());
  EXPECT_GT(j["ground_recall"].get<double>(), 0.5);
}

void expect_one_error_line(const std::string& args, const std::string& words) {
  auto r = test::run_vkterrain(args);
  EXPECT_NE(r.exit_code, 0) << args;
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << args << "\n" << r.err;
  EXPECT_NE(l[0].find(words), std::string::npos) << l[0];
}

TEST(PointLabelsCli, BadInputsGetOneErrorLine) {
  const Scan& s = classified();
  const std::string out = s.dir + "/out/point_labels.npy", ids = s.dir + "/ids.npy";
  std::vector<uint8_t> short_file(s.points - 1, 0);
  io::write_npy<uint8_t>(s.dir + "/short.npy", short_file, {short_file.size()});
  std::vector<uint8_t> bad(s.points, 7);
  io::write_npy<uint8_t>(s.dir + "/bad.npy", bad, {bad.size()});
  std::vector<uint8_t> ok(s.points, 9);
  io::write_npy<uint8_t>(ids, ok, {ok.size()});
  const std::string pts = " --points " + s.scan + " --point-labels " + ids;
  expect_one_error_line("eval --predicted-points " + s.dir + "/short.npy" + pts,
                        "the scan's point count");
  expect_one_error_line("eval --predicted-points " + s.dir + "/bad.npy" + pts, "point label 7");
  expect_one_error_line("eval --predicted-points " + out, "needs --points");
  expect_one_error_line(
      "eval --predicted-points " + out + " --labels " + s.dir + "/out/labels.npy" + pts,
      "without --labels");
  expect_one_error_line("classify " + s.dir + "/sim --out " + s.dir + "/many --point-picture x.png",
                        "one scan");
  expect_one_error_line("eval" + pts + " --predicted-points", "predicted-points");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --point-foot-band -1",
                        "point-foot-band");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --point-overhead 2000",
                        "point-overhead");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --point-surface-window 5",
                        "point-surface-window");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --point-foot-tolerance x",
                        "point-foot-tolerance");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --posterior-sweeps 8",
                        "is for --layers");
  expect_one_error_line(
      "classify " + s.scan + " --out " + s.dir + "/o --layers --posterior-sweeps 0",
      "posterior-sweeps");
  expect_one_error_line(
      "classify " + s.scan + " --out " + s.dir + "/o --layers --posterior-sweeps 10001",
      "posterior-sweeps");
  expect_one_error_line("classify " + s.scan + " --out " + s.dir + "/o --posterior-temperature 1",
                        "is for --layers");
  expect_one_error_line(
      "classify " + s.scan + " --out " + s.dir + "/o --layers --posterior-temperature -1",
      "posterior-temperature");
}

}  // namespace
}  // namespace vkt
