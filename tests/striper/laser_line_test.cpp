// SPDX-License-Identifier: Apache-2.0
// Laser-line extraction (shaders/laser_line_extract.comp) against its CPU reference, and both
// against the simulator's ground truth; calibration file faults.
#include "host/striper/laser_line.h"

#include <cmath>
#include <fstream>

#include "host/sim/striper_sim.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

using sim::calibration_of;

using sim::StriperTerrain;

std::vector<uint8_t> random_images(int w, int h, int n, uint32_t seed) {
  // Random background with one bright random line per column, some columns without one.
  auto noise = test::random_uints(size_t(w) * h * n, seed, 60);
  auto rows = test::random_uints(size_t(w) * n, seed + 1, uint32_t(h));
  auto drop = test::random_uints(size_t(w) * n, seed + 2, 10);
  std::vector<uint8_t> px(noise.begin(), noise.end());
  for (int i = 0; i < n; ++i)
    for (int u = 0; u < w; ++u) {
      if (drop[size_t(i) * w + u] == 0) continue;
      int r = int(rows[size_t(i) * w + u]);
      for (int d = -3; d <= 3; ++d) {
        int v = r + d;
        if (v >= 0 && v < h)
          px[(size_t(i) * h + v) * w + u] =
              uint8_t(std::min(255, 250 - 30 * std::abs(d) + int(noise[u] % 5)));
      }
    }
  return px;
}

class LaserLineTest : public test::VulkanTest {};

TEST_F(LaserLineTest, GpuMatchesCpuOnRandomImages) {
  sim::StriperGeometry g;
  auto cal = calibration_of(g);
  for (auto [w, h, n] : {std::tuple{640, 480, 3}, std::tuple{37, 21, 2}, std::tuple{5, 3, 1}}) {
    auto px = random_images(w, h, n, uint32_t(w * 7 + h));
    std::vector<striper::LinePoint> cpu(size_t(w) * n), gpu(size_t(w) * n);
    striper::extract_line_cpu(cal, px, w, h, n, {}, cpu);
    striper::LineExtractor ex(ctx(), cal, w, h, n);
    std::fill(gpu.begin(), gpu.end(), striper::LinePoint{123, 456, 789, -5});
    ex.run(px, n, gpu);
    int valid = 0;
    for (size_t i = 0; i < cpu.size(); ++i) {
      ASSERT_EQ(cpu[i].valid(), gpu[i].valid()) << "column " << i;
      ASSERT_EQ(cpu[i].strength, gpu[i].strength) << "column " << i;
      if (!cpu[i].valid()) {
        EXPECT_EQ(gpu[i].row, -1.0f);
        continue;
      }
      ++valid;
      EXPECT_NEAR(gpu[i].row, cpu[i].row, 1e-4f * std::max(1.0f, cpu[i].row)) << "column " << i;
      EXPECT_NEAR(gpu[i].x, cpu[i].x, 1e-5 * (std::abs(cpu[i].x) + 1e-3)) << "column " << i;
      EXPECT_NEAR(gpu[i].y, cpu[i].y, 1e-5 * (std::abs(cpu[i].y) + 1e-3)) << "column " << i;
    }
    EXPECT_GT(valid, int(cpu.size() / 2));  // most columns hold a line
    EXPECT_LT(valid, int(cpu.size()));      // and some were dropped
  }
}

TEST_F(LaserLineTest, ResubmittingReusesTheRecordedList) {
  sim::StriperGeometry g;
  auto cal = calibration_of(g);
  striper::LineExtractor ex(ctx(), cal, 640, 480, 2);
  for (uint32_t seed : {11u, 12u}) {
    for (int n : {2, 1}) {
      auto px = random_images(640, 480, n, seed);
      std::vector<striper::LinePoint> cpu(640 * n), gpu(640 * n);
      striper::extract_line_cpu(cal, px, 640, 480, n, {}, cpu);
      ex.run(px, n, gpu);
      for (size_t i = 0; i < cpu.size(); ++i) ASSERT_EQ(cpu[i].strength, gpu[i].strength) << i;
    }
  }
}

// Against the simulator's truth: sub-pixel rows and heights (the triangulation) on every terrain.
TEST_F(LaserLineTest, RecoversTheSimulatedLineAndHeights) {
  sim::StriperGeometry g;
  auto cal = calibration_of(g);
  striper::LineExtractor ex(ctx(), cal, g.width, g.height, 1);
  for (int t = 0; t < sim::kStriperTerrains; ++t) {
    sim::StriperImageSpec spec;
    spec.terrain = StriperTerrain(t);
    spec.seed = 100 + t;
    auto img = sim::render_striper_image(g, spec);
    std::vector<striper::LinePoint> pts(g.width);
    ex.run(img.image.pixels, 1, pts);
    double row_err = 0, height_err = 0;
    int both = 0, missed = 0, phantom = 0;
    for (int u = 0; u < g.width; ++u) {
      bool truth = !std::isnan(img.line_row[u]);
      if (truth && !pts[u].valid()) ++missed;
      if (!truth && pts[u].valid()) ++phantom;
      if (!truth || !pts[u].valid()) continue;
      ++both;
      row_err += std::pow(pts[u].row - img.line_row[u], 2);
      height_err += std::pow(pts[u].y - img.height_m[u], 2);
    }
    row_err = std::sqrt(row_err / both);
    height_err = std::sqrt(height_err / both);
    SCOPED_TRACE(sim::striper_terrain_name(spec.terrain));
    EXPECT_GT(both, g.width * 8 / 10);
    EXPECT_LT(missed, g.width / 50);
    // Albedo changes across the band pull the centre of mass; grass (wide, bright, saturating
    // line on blades) is the worst case.
    EXPECT_LT(row_err, spec.terrain == StriperTerrain::Grass ? 0.6 : 0.35);  // pixels
    RecordProperty(std::string("rms_row_px_") + sim::striper_terrain_name(spec.terrain),
                   std::to_string(row_err));
    EXPECT_LT(height_err, 0.5e-3);  // metres: sub-millimetre
  }
}

TEST_F(LaserLineTest, EmptyImageHasNoLine) {
  sim::StriperGeometry g;
  sim::StriperImageSpec spec;
  spec.laser_off = true;
  auto img = sim::render_striper_image(g, spec);
  std::vector<striper::LinePoint> pts(g.width);
  striper::LineExtractor ex(ctx(), calibration_of(g), g.width, g.height, 1);
  ex.run(img.image.pixels, 1, pts);
  for (auto& p : pts) ASSERT_FALSE(p.valid());
}

TEST_F(LaserLineTest, WrongSizesAreRejected) {
  sim::StriperGeometry g;
  striper::LineExtractor ex(ctx(), calibration_of(g), 64, 48, 1);
  std::vector<uint8_t> px(64 * 47);
  std::vector<striper::LinePoint> pts(64);
  EXPECT_THROW(ex.run(px, 1, pts), std::invalid_argument);
  EXPECT_THROW(striper::extract_line_cpu(calibration_of(g), px, 64, 48, 1, {}, pts),
               std::invalid_argument);
}

TEST(Calibration, FaultsNameTheFile) {
  auto dir = test::temp_dir("cal");
  auto expect_error = [&](const std::string& text, const std::string& what) {
    std::string path = dir + "/c.json";
    std::ofstream(path) << text;
    try {
      striper::read_calibration(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("{", "JSON");
  expect_error("{\"width\": 640}", "homography");
  expect_error("{\"homography\": [[1,0,0],[0,1,0]]}", "3 rows");
  expect_error("{\"homography\": [[1,0,0],[0,1,0],[0,0,\"a\"]]}", "non-number");
  expect_error("{\"homography\": [[1,2,3],[2,4,6],[0,0,1]]}", "singular");
  // Sizes beyond int's range must not wrap into range (4294967936 = 2^32 + 640).
  const std::string h = "\"homography\": [[1,0,0],[0,1,0],[0,0,1]]";
  expect_error("{" + h + ", \"width\": 4294967936, \"height\": 480}", "out of range");
  expect_error("{" + h + ", \"width\": 640, \"height\": 4294967776}", "out of range");
  expect_error("{" + h + ", \"width\": -4294966656, \"height\": 480}", "out of range");
  expect_error("{" + h + ", \"width\": 18446744073709551615, \"height\": 480}", "out of range");
  expect_error("{" + h + ", \"width\": 0, \"height\": 480}", "out of range");
  EXPECT_THROW(striper::read_calibration(dir + "/missing.json"), std::runtime_error);
}

TEST(Calibration, SimulatorFileRoundTrips) {
  auto dir = test::temp_dir("cal2");
  sim::StriperGeometry g;
  sim::write_striper_calibration(dir + "/calibration.json", g);
  auto c = striper::read_calibration(dir + "/calibration.json");
  EXPECT_EQ(c.width, 640);
  // The flat-ground line at the image centre is at height 0, lateral 0.
  double x, y;
  ASSERT_TRUE(c.to_plane(319.5, 239.5, x, y));
  EXPECT_NEAR(x, 0.0, 1e-9);
  EXPECT_NEAR(y, 0.0, 1e-9);
  // The line spans about 45 cm across the image.
  double xl, xr;
  c.to_plane(0, 239.5, xl, y);
  c.to_plane(639, 239.5, xr, y);
  EXPECT_NEAR(xl - xr, 0.45, 0.01);
}

}  // namespace
}  // namespace vkt
