// SPDX-License-Identifier: Apache-2.0
// The grid commands end to end, as a user runs them: simulate -> features -> train -> convert,
// and each bad input giving one error line and a non-zero exit.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>

#include "host/grid/class_model.h"
#include "host/grid/train_recipe.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

TEST(GridCli, SimulateFeaturesTrainConvert) {
  std::string dir = test::temp_dir("cli_grid");
  auto sim = test::run_vkterrain(
      "simulate scan --scene urban --seed 4 --grid-size 30 --cell 0.5 --azimuth-steps 512 --out " +
      dir + "/s");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  auto again = test::run_vkterrain(
      "simulate scan --scene urban --seed 4 --grid-size 30 --cell 0.5 --azimuth-steps 512 --out " +
      dir + "/t");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(io::read_file_bytes(dir + "/s/scan.bin"), io::read_file_bytes(dir + "/t/scan.bin"));
  EXPECT_EQ(io::read_file_bytes(dir + "/s/truth.png"), io::read_file_bytes(dir + "/t/truth.png"));

  for (const char* backend : {"cpu", "vulkan"}) {
    auto f = test::run_vkterrain(std::string("features cells ") + dir +
                                 "/s/scan.bin --grid-size 30 --cell 0.5 --backend " + backend +
                                 " --json --out " + dir + "/f_" + backend + ".npy");
    ASSERT_EQ(f.exit_code, 0) << f.err;
    auto j = nlohmann::json::parse(f.out);
    EXPECT_EQ(j["backend"], backend);
    EXPECT_EQ(j["rows"], 60);
  }
  std::vector<size_t> shape;
  auto cpu = io::read_npy_as<float>(dir + "/f_cpu.npy", &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{60, 60, size_t(grid::kCellFeatureCount)}));
  auto gpu = io::read_npy_as<float>(dir + "/f_vulkan.npy", &shape);
  EXPECT_LT(test::normwise_relative_error(gpu, cpu), 1e-6);

  // --heights ground: levelled to the ground plane found in the scan (the simulated sensor is
  // 1.73 m above level ground), as classify bins the scan for a ground-frame model.
  auto levelled = test::run_vkterrain("features cells " + dir +
                                      "/s/scan.bin --grid-size 30 --heights ground --backend cpu "
                                      "--json --out " +
                                      dir + "/f_ground.npy");
  ASSERT_EQ(levelled.exit_code, 0) << levelled.err;
  EXPECT_EQ(nlohmann::json::parse(levelled.out)["heights"], "ground");
  auto ground = io::read_npy_as<float>(dir + "/f_ground.npy", &shape);
  auto median_mean_height = [](const std::vector<float>& v) {
    std::vector<float> h;
    for (size_t c = 0; c < v.size(); c += grid::kCellFeatureCount)
      if (v[c + grid::kCount] > 0) h.push_back(v[c + grid::kMeanHeight]);
    std::nth_element(h.begin(), h.begin() + long(h.size() / 2), h.end());
    return h[h.size() / 2];
  };
  EXPECT_LT(median_mean_height(cpu), -1.4f);
  EXPECT_NEAR(median_mean_height(ground), 0.0f, 0.2f);

  auto list = test::run_vkterrain("features cells --list");
  ASSERT_EQ(list.exit_code, 0);
  EXPECT_EQ(test::lines(list.out), grid::cell_feature_names());

  auto train = test::run_vkterrain("train --scans " + dir + "/s " + dir +
                                   "/t --grid-size 30 --cell 0.5 --backend cpu --json --out " +
                                   dir + "/m.json");
  ASSERT_EQ(train.exit_code, 0) << train.err;
  grid::ClassModel m = grid::ClassModel::load(dir + "/m.json");
  EXPECT_EQ(m.training_scans, 2u);
  // no options: one of the built-in recipes (bands, obstacle mixture, prior), chosen by
  // leave-one-scan-out, as the JSON names it
  const auto j = nlohmann::json::parse(train.out);
  ASSERT_EQ(j["recipe_trials"].size(), grid::candidate_recipes().size());
  bool found = false;
  for (const auto& c : grid::candidate_recipes()) {
    if (c.name != j["recipe"]) continue;
    found = true;
    EXPECT_EQ(m.features, c.recipe.features);
    EXPECT_EQ(m.max_z, c.recipe.max_z);
    EXPECT_EQ(m.height_cap_m, c.recipe.height_cap_m);
  }
  EXPECT_TRUE(found) << train.out;
  EXPECT_FALSE(m.components.empty());
  EXPECT_NE(m.class_offset[grid::kRoad], 0.0f);
  auto level = test::run_vkterrain("train --scans " + dir + "/s --recipe level --grid-size 30 " +
                                   "--backend cpu --out " + dir + "/l.json");
  ASSERT_EQ(level.exit_code, 0) << level.err;
  EXPECT_EQ(grid::ClassModel::load(dir + "/l.json").features, grid::level_road_recipe().features);
  EXPECT_EQ(grid::ClassModel::load(dir + "/l.json").max_z, grid::level_road_recipe().max_z);
  auto plain = test::run_vkterrain("train --plain --scans " + dir + "/s " + dir +
                                   "/t --grid-size 30 --backend cpu --out " + dir + "/p.json");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  grid::ClassModel p = grid::ClassModel::load(dir + "/p.json");
  EXPECT_EQ(p.features, grid::default_model_features());
  EXPECT_TRUE(p.components.empty());
  EXPECT_FALSE(std::isfinite(p.max_z));

  auto conv = test::run_vkterrain("convert " + dir + "/s/scan.bin " + dir +
                                  "/c.pcd --pcd-encoding binary_compressed");
  ASSERT_EQ(conv.exit_code, 0) << conv.err;
  auto conv2 = test::run_vkterrain("convert " + dir + "/c.pcd " + dir + "/c.bin");
  ASSERT_EQ(conv2.exit_code, 0) << conv2.err;
  EXPECT_EQ(io::read_file_bytes(dir + "/s/scan.bin"), io::read_file_bytes(dir + "/c.bin"));
}

void expect_one_error_line(const test::CommandResult& r, const std::string& fragment) {
  EXPECT_NE(r.exit_code, 0);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
  EXPECT_NE(l[0].find(fragment), std::string::npos) << l[0];
}

TEST(GridCli, BadInputGivesOneErrorLine) {
  std::string dir = test::temp_dir("cli_grid_bad");
  auto put = [&](const std::string& name, const std::string& bytes) {
    io::write_file_bytes(dir + "/" + name, std::vector<uint8_t>(bytes.begin(), bytes.end()));
    return dir + "/" + name;
  };
  expect_one_error_line(
      test::run_vkterrain("convert " + put("t.bin", std::string(17, 'x')) + " " + dir + "/o.pcd"),
      "not a multiple of 16");
  expect_one_error_line(test::run_vkterrain("convert " + put("e.bin", "") + " " + dir + "/o.pcd"),
                        "no points");
  expect_one_error_line(test::run_vkterrain("convert " + dir + "/missing.pcd " + dir + "/o.bin"),
                        "cannot open");
  expect_one_error_line(
      test::run_vkterrain("convert " + put("ok.bin", std::string(16, '\0')) + " " + dir + "/o.txt"),
      "unknown point-cloud extension");
  io::PointCloud c = {{1, 2, -1, 0}, {NAN, 0, 0, 0}, {3, 1, -1, 0}};
  io::write_point_cloud(dir + "/nan.bin", c);
  expect_one_error_line(test::run_vkterrain("features cells " + dir +
                                            "/nan.bin --backend cpu --out " + dir + "/f.npy"),
                        "NaN");
  auto dropped = test::run_vkterrain(
      "features cells " + dir + "/nan.bin --drop-invalid --backend cpu --out " + dir + "/f.npy");
  EXPECT_EQ(dropped.exit_code, 0) << dropped.err;
  EXPECT_NE(dropped.err.find("dropped 1 points with NaN or infinite values"), std::string::npos)
      << dropped.err;
  expect_one_error_line(
      test::run_vkterrain("features cells " + dir + "/nan.bin --drop-invalid --grid-size 5 --out " +
                          dir + "/f.npy"),
      "grid size");
  expect_one_error_line(
      test::run_vkterrain("features cells " + dir +
                          "/nan.bin --drop-invalid --ground-window 20 --out " + dir + "/f.npy"),
      "ground window");
  expect_one_error_line(
      test::run_vkterrain("features cells " + dir +
                          "/nan.bin --drop-invalid --ground-window -1 --out " + dir + "/f.npy"),
      "ground window");
  expect_one_error_line(test::run_vkterrain("features cells " + dir +
                                            "/nan.bin --drop-invalid --out " + dir + "/f.png"),
                        "must end in .npy");
  expect_one_error_line(
      test::run_vkterrain("features cells " + dir +
                          "/nan.bin --drop-invalid --heights level --out " + dir + "/f.npy"),
      "--heights");
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir + "/m.json"),
                        "no scan.bin");
  // The options of issue 25: the height cap, the fit, the features' cap.
  for (const char* cap : {"0", "-1", "5000", "tall"})
    expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --height-cap " + cap +
                                              " --out " + dir + "/m.json"),
                          "--height-cap");
  expect_one_error_line(
      test::run_vkterrain("train --scans " + dir + " --fit median --out " + dir + "/m.json"),
      "--fit");
  expect_one_error_line(
      test::run_vkterrain("features cells " + dir +
                          "/nan.bin --drop-invalid --height-cap 0 --out " + dir + "/f.npy"),
      "--height-cap");
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir +
                                            "/m.json --split tree:count:4"),
                        "--split");
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir +
                                            "/m.json --split road:count:4,2"),
                        "edges must increase");
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir +
                                            "/m.json --plain --band-offset obstacle:-1"),
                        "needs --split");  // the built-in recipe has bands; the plain one none
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir +
                                            "/m.json --split road:count:4 --band-offset road:x"),
                        "not a number");
  expect_one_error_line(test::run_vkterrain("train --scans " + dir + " --out " + dir +
                                            "/m.json --class-offset 0 0 nan"),
                        "finite");
  expect_one_error_line(
      test::run_vkterrain("bench quality --scenes rural --seeds 7 --split obstacle:colour:1"),
      "unknown feature");
  expect_one_error_line(
      test::run_vkterrain("bench quality --scenes rural --seeds 7 --component-offset obstacle:1,2"),
      "count bands");
  auto unknown = test::run_vkterrain("simulate scan --scene moon --out " + dir + "/x");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_EQ(test::lines(unknown.err).size(), 1u) << unknown.err;
  auto flag = test::run_vkterrain("features cells --frobnicate");
  EXPECT_NE(flag.exit_code, 0);
  EXPECT_EQ(test::lines(flag.err).size(), 1u) << flag.err;
}

}  // namespace
}  // namespace vkt
