// SPDX-License-Identifier: Apache-2.0
// Striper features and classifier: GPU stages against the CPU references, the profile
// resampling, the PNN runner, a small end-to-end classification, and `vkterrain striper` /
// `vkterrain simulate striper` with their bad-input cases.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/io/image.h"
#include "host/sim/striper_sim.h"
#include "host/striper/classifier.h"
#include "perf/repro/striper_experiments.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

using sim::calibration_of;

namespace fs = std::filesystem;
using sim::StriperTerrain;

// n images per terrain, seeds from `seed`, with their labels.
std::vector<uint8_t> render_batch(int per_terrain, uint64_t seed, std::vector<int32_t>& labels,
                                  std::vector<std::string>& names) {
  sim::StriperGeometry g;
  std::vector<uint8_t> px;
  for (int t = 0; t < 4; ++t)
    for (int i = 0; i < per_terrain; ++i) {
      sim::StriperImageSpec s;
      s.terrain = StriperTerrain(t);
      s.seed = seed + 100 * t + i;
      s.lux = 400 + 50 * i;
      auto img = sim::render_striper_image(g, s);
      px.insert(px.end(), img.image.pixels.begin(), img.image.pixels.end());
      labels.push_back(t);
      names.push_back("image" + std::to_string(names.size()));
    }
  return px;
}

class StriperPipelineTest : public test::VulkanTest {};

TEST_F(StriperPipelineTest, GpuFeaturesMatchCpu) {
  std::vector<int32_t> labels;
  std::vector<std::string> names;
  auto px = render_batch(2, 500, labels, names);
  auto cal = calibration_of(sim::StriperGeometry{});
  striper::FeatureExtractor cpu(nullptr, cal), gpu(&ctx(), cal, {}, 8);
  auto fc = cpu.run(px, 8, names);
  auto fg = gpu.run(px, 8, names);
  ASSERT_EQ(fg.count, 8u);
  ASSERT_EQ(fg.spectrum.size(), 8u * 257);
  ASSERT_EQ(fg.texture.size(), 8u * 4);
  EXPECT_LT(test::normwise_relative_error(fg.profile, fc.profile), 1e-5);
  EXPECT_LT(test::normwise_relative_error(fg.spectrum, fc.spectrum), 1e-4);
  for (int k = 0; k < 4; ++k) {  // per texture feature (their scales differ)
    std::vector<float> a, b;
    for (int i = 0; i < 8; ++i)
      a.push_back(fg.texture[i * 4 + k]), b.push_back(fc.texture[i * 4 + k]);
    EXPECT_LT(test::normwise_relative_error(a, b), 1e-4) << "texture feature " << k;
  }
  for (float v : fg.spectrum) ASSERT_TRUE(std::isfinite(v));
  // A partial batch through the same extractor gives the same rows.
  auto f3 = gpu.run(std::span<const uint8_t>(px.data(), px.size() / 8 * 3), 3,
                    std::span<const std::string>(names.data(), 3));
  for (size_t i = 0; i < f3.spectrum.size(); ++i)
    ASSERT_NEAR(f3.spectrum[i], fg.spectrum[i], 1e-6 + 1e-5 * std::abs(fg.spectrum[i]));
}

TEST(StriperProfile, ResamplesOntoTheGridAndRejectsMissingLines) {
  striper::FeatureConfig c;
  c.profile_length = 16;
  c.profile_half_width_m = 0.1;
  std::vector<striper::LinePoint> line;
  for (int u = 0; u < 100; ++u) {  // x from +0.12 down to -0.12, y = 2 x + 0.01
    float x = 0.12f - 0.24f * u / 99.0f;
    line.push_back({float(u), x, 2 * x + 0.01f, 50.0f});
  }
  line[40].strength = 0;  // a gap is bridged
  auto p = striper::resample_profile(line, c, "img");
  ASSERT_EQ(p.size(), 16u);
  for (int k = 0; k < 16; ++k) {
    double x = -0.1 + (k + 0.5) * 0.2 / 16;
    EXPECT_NEAR(p[k], 2 * x + 0.01, 1e-5);
  }
  for (auto& q : line) q.strength = 0;
  try {
    striper::resample_profile(line, c, "empty.png");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("empty.png: no laser line"), std::string::npos)
        << e.what();
  }
  for (int u = 0; u < 30; ++u) line[u].strength = 10;
  try {
    striper::resample_profile(line, c, "short.png");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("only 30 of 100 columns"), std::string::npos) << e.what();
  }
}

TEST(StriperProfile, BandStaysInsideTheImage) {
  std::vector<striper::LinePoint> line(10, {470.0f, 0, 0, 9});
  EXPECT_EQ(striper::band_top(line, 480, 64), 480 - 64);
  for (auto& p : line) p.row = 100;
  EXPECT_EQ(striper::band_top(line, 480, 64), 68);
  EXPECT_EQ(striper::band_top(line, 40, 64), 0);
}

TEST_F(StriperPipelineTest, ClassifiesSimulatedTerrains) {
  std::vector<int32_t> ltr, lva, lte;
  std::vector<std::string> ntr, nva, nte;
  auto ptr = render_batch(6, 1000, ltr, ntr), pva = render_batch(4, 2000, lva, nva),
       pte = render_batch(4, 3000, lte, nte);
  auto cal = calibration_of(sim::StriperGeometry{});
  striper::FeatureExtractor fx(&ctx(), cal, {}, 24);
  auto ftr = fx.run(ptr, 24, ntr), fva = fx.run(pva, 16, nva), fte = fx.run(pte, 16, nte);
  for (auto set : {striper::FeatureSet::Frequency, striper::FeatureSet::Texture,
                   striper::FeatureSet::Combined}) {
    SCOPED_TRACE(striper::feature_set_name(set));
    auto c = striper::fit_classifier(&ctx(), set, ftr, ltr, fva, lva, 10);
    EXPECT_EQ(c.pnn.dims(), set == striper::FeatureSet::Frequency ? 10u
                            : set == striper::FeatureSet::Texture ? 4u
                                                                  : 14u);
    EXPECT_EQ(c.pnn.sigma.size(), set == striper::FeatureSet::Combined ? 2u : 1u);
    auto gpu = c.predict(&ctx(), fte), cpu = c.predict(nullptr, fte);
    EXPECT_EQ(gpu, cpu);
    striper::PnnRunner runner(ctx(), c, 16);
    EXPECT_EQ(runner.predict(fte), cpu);
    int right = 0;
    for (size_t i = 0; i < cpu.size(); ++i) right += cpu[i] == lte[i];
    EXPECT_GE(right, 12) << "of 16";  // well above chance (4 of 16)
  }
}

// ---- the CLI -----------------------------------------------------------------------------

class StriperCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    data_ = new std::string(test::temp_dir("striper-data"));
    auto r = test::run_vkterrain(
        "simulate striper --seed 3 --samples 2 --indoor-samples 2 --red-sand-samples 2 --out " +
        *data_);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*data_);
    delete data_;
  }
  // A copy of the data set to break.
  std::string copy(const std::string& name) {
    auto dir = test::temp_dir(name);
    fs::copy(*data_, dir, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
    return dir;
  }
  static void expect_one_line_error(const test::CommandResult& r, const std::string& what) {
    EXPECT_EQ(r.exit_code, 1) << r.err;
    auto l = test::lines(r.err);
    ASSERT_EQ(l.size(), 1u) << r.err;
    EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find(what), std::string::npos) << l[0];
  }
  static std::string* data_;
};
std::string* StriperCli::data_ = nullptr;

TEST_F(StriperCli, RunsEndToEndWithJson) {
  auto out = test::temp_dir("out");
  auto r = test::run_vkterrain("striper --data " + *data_ + " --out " + out +
                               " --latency-images 2 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* set : {"frequency", "texture", "combined"}) {
    for (const char* t : {"asphalt", "grass", "gravel", "sand", "average"}) {
      double a = j["accuracy"][set][t].get<double>();
      EXPECT_GE(a, 0.0);
      EXPECT_LE(a, 1.0);
    }
    EXPECT_TRUE(fs::exists(out + "/sequence_" + std::string(set) + ".svg"));
    EXPECT_TRUE(fs::exists(out + "/pareto_" + std::string(set) + ".svg"));
  }
  EXPECT_GE(j["update_rule"]["n"].get<int>(), 1);
  EXPECT_GE(j["update_rule"]["eta"].get<double>(), 0.5);
  EXPECT_LE(j["update_rule"]["robustness"].get<double>(), 1.0);
  EXPECT_TRUE(j["update_rule"].contains("max_delay"));
  EXPECT_TRUE(j["red_sand"]["frequency"].contains("sand"));
  EXPECT_TRUE(j["indoor"]["texture"].contains("0.24"));
  EXPECT_GT(j["latency"]["median_ms"].get<double>(), 0.0);
  // auto: Vulkan on a GPU; on a CPU device (lavapipe) the CPU path, faster end to end there
  // (tools/vkterrain/auto_backend.cpp, perf/results/auto-backend.md).
  EXPECT_TRUE(j["backend"] == "vulkan" || j["backend"] == "cpu") << j["backend"];
  EXPECT_TRUE(fs::exists(out + "/report.md"));
  EXPECT_TRUE(fs::exists(out + "/result.json"));
}

TEST_F(StriperCli, SimulatorIsDeterministicPerSeed) {
  auto one = test::temp_dir("one"), two = test::temp_dir("two"), three = test::temp_dir("three");
  const std::string args =
      "simulate striper --samples 1 --indoor-samples 1 --red-sand-samples 1 --out ";
  ASSERT_EQ(test::run_vkterrain(args + one + " --seed 5").exit_code, 0);
  ASSERT_EQ(test::run_vkterrain(args + two + " --seed 5").exit_code, 0);
  ASSERT_EQ(test::run_vkterrain(args + three + " --seed 6").exit_code, 0);
  for (const char* f : {"train/000003.png", "red_sand/000000.png", "indoor_0.24/000002.png",
                        "test/line_rows.npy", "manifest.json", "calibration.json"}) {
    std::ifstream a(one + "/" + f, std::ios::binary), b(two + "/" + f, std::ios::binary);
    std::string sa((std::istreambuf_iterator<char>(a)), {}),
        sb((std::istreambuf_iterator<char>(b)), {});
    EXPECT_FALSE(sa.empty()) << f;
    EXPECT_EQ(sa, sb) << f;
  }
  EXPECT_NE(io::read_gray_image(one + "/train/000003.png").pixels,
            io::read_gray_image(three + "/train/000003.png").pixels);
}

TEST_F(StriperCli, ImageOfTheWrongSize) {
  auto dir = copy("wrongsize");
  io::GrayImage small;
  small.width = 320;
  small.height = 240;
  small.pixels.assign(320 * 240, 7);
  io::write_png(dir + "/train/000001.png", small);
  expect_one_line_error(
      test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o --backend cpu"),
      "train/000001.png: image is 320 x 240, the calibration is for 640 x 480");
}

TEST_F(StriperCli, MissingCalibration) {
  auto dir = copy("nocal");
  fs::remove(dir + "/calibration.json");
  expect_one_line_error(test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o"),
                        "calibration.json: calibration file not found");
}

TEST_F(StriperCli, EmptyLine) {
  auto dir = copy("noline");
  sim::StriperImageSpec s;
  s.laser_off = true;
  io::write_png(dir + "/validation/000002.png",
                sim::render_striper_image(sim::StriperGeometry{}, s).image);
  expect_one_line_error(test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o"),
                        "validation/000002.png: no laser line found");
}

TEST_F(StriperCli, OtherBadInput) {
  auto dir = copy("bad");
  expect_one_line_error(
      test::run_vkterrain("striper --data " + dir + "/nothing --out " + dir + "/o"),
      "no such data directory");
  {  // truncated image
    std::string f = dir + "/test/000000.png";
    auto size = fs::file_size(f);
    fs::resize_file(f, size / 2);
    expect_one_line_error(
        test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o --backend cpu"),
        "000000.png");
  }
  {  // truncated manifest
    std::string f = dir + "/manifest.json";
    fs::resize_file(f, 40);
    expect_one_line_error(test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o"),
                          "manifest.json: not valid JSON");
  }
  auto r = test::run_vkterrain("striper --data " + dir + " --out " + dir + "/o --features colour");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
  r = test::run_vkterrain("simulate striper --samples 0 --out " + dir + "/s");
  EXPECT_EQ(r.exit_code, 2);
  r = test::run_vkterrain("simulate striper --out " + dir + "/s --bogus");
  EXPECT_EQ(r.exit_code, 2);
}

}  // namespace
}  // namespace vkt
