// SPDX-License-Identifier: Apache-2.0
// The scan simulator: determinism, sensor geometry, occlusion, truth, and the cell-feature
// passes agreeing on the CPU and on lavapipe for scans of all three scenes.
#include "host/sim/scan_sim.h"

#include <cmath>

#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"
#include "tests/support/vk_test.h"

namespace vkt::sim {
namespace {

ScanSimOptions small(const std::string& scene, uint64_t seed, int steps = 512) {
  ScanSimOptions o;
  o.scene = scene;
  o.seed = seed;
  o.grid = {40.0f, 0.5f};
  o.azimuth_steps = steps;
  return o;
}

TEST(ScanSim, SameSeedSameScanOtherSeedOtherScan) {
  SimulatedScan a = simulate_scan(small("rural", 7)), b = simulate_scan(small("rural", 7));
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(io::Point)));
  EXPECT_EQ(a.truth, b.truth);
  SimulatedScan c = simulate_scan(small("rural", 8));
  EXPECT_NE(a.truth, c.truth);
}

TEST(ScanSim, FullScanHasAboutHundredTwentyThousandReturnsAndRealGeometry) {
  ScanSimOptions o;
  o.scene = "urban";
  o.seed = 3;
  SimulatedScan s = simulate_scan(o);
  EXPECT_EQ(s.shots, 2048u * 64u);
  EXPECT_GT(s.points.size(), 80000u);
  EXPECT_LE(s.points.size(), s.shots);
  EXPECT_EQ(s.rows, 200);
  float max_el = -90, min_el = 90, max_r = 0;
  for (const auto& p : s.points) {
    float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    float el = std::asin(p.z / r) * 180.0f / 3.14159265f;
    max_el = std::max(max_el, el), min_el = std::min(min_el, el), max_r = std::max(max_r, r);
    ASSERT_GE(r, 2.4f);
    ASSERT_GE(p.intensity, 0.0f);
    ASSERT_LE(p.intensity, 1.0f);
  }
  EXPECT_LE(max_el, 4.98f);
  EXPECT_GE(min_el, -24.86f);
  EXPECT_LT(min_el, -24.0f);
  EXPECT_LE(max_r, 120.0f);
}

// The truth rule (host/sim/README.md): a return that meets the wall's vertical face counts as
// a wall hit; the flat ground in front of the wall is not "steep"; sources and heights.
TEST(ScanSim, TruthCreditsVerticalFacesAndKeepsFlatGroundNextToThemDrivable) {
  ScanSimOptions o = small("test-wall", 1, 1024);
  o.attitude_sigma_deg = 0.0f;
  SimulatedScan s = simulate_scan(o);
  ASSERT_EQ(s.truth_source.size(), s.truth.size());
  ASSERT_EQ(s.object_height.size(), s.truth.size());
  grid::GridSpec g = o.grid;
  size_t face = 0, face_obstacle = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const auto& p = s.points[i];
    if (!(p.x > 9.95f && p.x < 10.05f && std::abs(p.y) < 4.5f && p.z > -1.5f))
      continue;  // on the face
    size_t c = size_t(grid::cell_index(g, p.x, p.y));
    ++face;
    face_obstacle += s.truth[c] == grid::kObstacle && s.truth_source[c] == kSourceWall &&
                     s.obstacle_returns[c] > 0;
  }
  EXPECT_GT(face, 50u);
  EXPECT_EQ(face_obstacle, face);
  size_t steep = 0, obstacles = 0;
  for (size_t c = 0; c < s.truth.size(); ++c) {
    steep += s.truth_source[c] == kSourceSteep;
    if (s.truth[c] == grid::kObstacle) {
      ++obstacles;
      EXPECT_EQ(s.truth_source[c], kSourceWall);
    }
  }
  EXPECT_EQ(steep, 0u) << "flat ground next to a wall is not a slope";
  EXPECT_GT(obstacles, 0u);
  EXPECT_EQ(s.truth[size_t(grid::cell_index(g, 9.25f, 0.0f))], grid::kRoad)
      << "the ground in front of the wall";
  EXPECT_NEAR(s.object_height[size_t(grid::cell_index(g, 10.2f, 0.0f))], 2.5f, 1e-3f);
  // Visible returns: on the wall above the clearance; the face cells in front (returns from
  // 0.25 m up to 2.5 m) have them, and no cell has more visible than obstacle returns.
  ASSERT_EQ(s.visible_obstacle_returns.size(), s.truth.size());
  size_t visible_cells = 0;
  for (size_t c = 0; c < s.truth.size(); ++c) {
    EXPECT_LE(s.visible_obstacle_returns[c], s.obstacle_returns[c]);
    visible_cells += s.visible_obstacle_returns[c] > 0;
  }
  EXPECT_GT(visible_cells, 0u);
  EXPECT_GT(s.visible_obstacle_returns[size_t(grid::cell_index(g, 10.02f, 0.0f))], 0u);
  EXPECT_EQ(truth_source_names().size(), size_t(kSourceSteep) + 1);
}

TEST(ScanSim, WallCastsAShadowWithoutReturns) {
  ScanSimOptions o = small("test-wall", 1, 1024);
  o.attitude_sigma_deg = 0.0f;
  SimulatedScan s = simulate_scan(o);
  size_t on_wall = 0, in_shadow = 0, beside = 0;
  for (const auto& p : s.points) {
    if (p.x > 9.9f && p.x < 10.4f && std::abs(p.y) < 5.0f) ++on_wall;
    if (p.x > 10.6f && std::abs(p.y) < 0.45f * p.x) ++in_shadow;
    if (p.x > 12.0f && std::abs(p.y) > 0.6f * p.x) ++beside;
  }
  EXPECT_GT(on_wall, 100u);
  EXPECT_EQ(in_shadow, 0u);
  EXPECT_GT(beside, 100u);
  // Truth: the wall's cells are obstacle, the shadow is unknown, the open ground road.
  grid::GridSpec g = o.grid;
  auto cell = [&](float x, float y) { return s.truth[size_t(grid::cell_index(g, x, y))]; };
  EXPECT_EQ(cell(10.2f, 0.0f), grid::kObstacle);
  EXPECT_EQ(cell(15.0f, 0.0f), grid::kUnknown);
  EXPECT_EQ(cell(-8.0f, 0.0f), grid::kRoad);
}

TEST(ScanSim, EverySceneHasEveryClass) {
  for (const std::string scene : {"urban", "rural", "forest"}) {
    SimulatedScan s = simulate_scan(small(scene, 11, 1024));
    size_t n[4] = {0, 0, 0, 0};
    for (uint8_t t : s.truth) {
      ASSERT_LE(t, 3);
      ++n[t];
    }
    for (int k = 0; k < 4; ++k) EXPECT_GT(n[k], 10u) << scene << " class " << k;
  }
}

TEST(ScanSim, BadOptionsAreRefused) {
  ScanSimOptions o = small("desert", 1);
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
  o = small("rural", 1);
  o.grid.size_m = 500;
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
  o = small("rural", 1);
  o.range_noise_m = NAN;
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
  o = small("rural", 1);
  o.sensor = "hdl-64";
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
  o = small("rural", 1);
  o.max_range_m = 200.0f;  // past the scene's edge
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
  o = small("rural", 1);
  o.min_range_m = -1.0f;
  EXPECT_THROW(simulate_scan(o), std::invalid_argument);
}

// Issue 28 item 5: the default is the HDL-64E S2 with the figures it always had, so its scans
// keep their bytes (checked on the CLI too: perf/results/sensors.md).
TEST(ScanSim, TheDefaultSensorIsTheHdl64eS2AsBefore) {
  ScanSimOptions plain = small("forest", 3, 256), spelled = plain;
  spelled.sensor = "hdl64e-s2";
  spelled.min_range_m = 2.5f;
  spelled.max_range_m = 120.0f;
  spelled.range_noise_m = 0.02f;
  SimulatedScan a = simulate_scan(plain), b = simulate_scan(spelled);
  EXPECT_EQ(a.shots, 256u * 64u);
  ASSERT_EQ(a.points.size(), b.points.size());
  EXPECT_EQ(0, std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(io::Point)));
  EXPECT_EQ(a.truth, b.truth);
}

// Every sensor of the table casts its own beams: as many shots as beams x steps, returns within
// its range, and --sensor auto tells it from the points (the HDL-64E S3 has the S2's table).
TEST(ScanSim, EverySensorCastsItsOwnBeams) {
  for (const sensors::SensorSpec& spec : sensors::sensor_table()) {
    ScanSimOptions o = small("rural", 5, 360);
    o.sensor = spec.name;
    o.sensor_height_m = 1.3f;
    SimulatedScan s = simulate_scan(o);
    EXPECT_EQ(s.shots, 360u * size_t(spec.beams())) << spec.name;
    EXPECT_GT(s.points.size(), s.shots / 4) << spec.name;
    const float min_range = std::isfinite(spec.min_range_m) ? spec.min_range_m : 2.5f;
    for (const io::Point& p : s.points) {
      float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
      ASSERT_GE(r, min_range) << spec.name;
      ASSERT_LE(r, 120.0f) << spec.name;
    }
    sensors::SensorDetection d = sensors::detect_sensor(s.points);
    ASSERT_NE(d.closest, nullptr) << spec.name;
    EXPECT_EQ(d.closest->name, spec.name == "hdl64e-s3" ? "hdl64e-s2" : spec.name)
        << d.beams_deg.size() << " beams, distance " << d.match_distance;
  }
}

// The height is the sensor's above the ground under it: on the flat calibration scene, level,
// the ground returns lie that far below the sensor.
TEST(ScanSim, TheSensorHeightIsTheGroundsDepthBelowTheSensor) {
  for (float height : {0.6f, 1.73f, 3.0f}) {
    ScanSimOptions o = small("test-wall", 1, 256);
    o.sensor = "vlp16";
    o.attitude_sigma_deg = 0.0f;
    o.range_noise_m = 0.0f;
    o.sensor_height_m = height;
    SimulatedScan s = simulate_scan(o);
    size_t ground = 0;
    for (const io::Point& p : s.points) {
      if (p.x > 0) continue;  // behind the sensor: no wall
      EXPECT_NEAR(p.z, -height, 0.02f) << height;
      ++ground;
    }
    EXPECT_GT(ground, 100u) << height;
  }
}

TEST(ScanSim, WritesScanTruthAndPicture) {
  std::string dir = test::temp_dir("sim_write") + "/out";
  SimulatedScan s = simulate_scan(small("forest", 2, 256));
  write_simulated_scan(dir, s);
  io::PointCloud back = io::read_point_cloud(dir + "/scan.bin");
  EXPECT_EQ(back.size(), s.points.size());
  std::vector<size_t> shape;
  EXPECT_EQ(io::read_npy_as<uint8_t>(dir + "/truth.npy", &shape), s.truth);
  EXPECT_EQ(shape, (std::vector<size_t>{80, 80}));
  // 4 pixels a cell, with a title and a legend around the grid.
  io::GrayImage png = io::read_gray_image(dir + "/truth.png");
  EXPECT_GT(png.width, 80 * 4);
  EXPECT_GT(png.height, 80 * 4);
}

class ScanFeaturesVulkan : public test::VulkanTest {};

TEST_F(ScanFeaturesVulkan, AllScenesBinAndFeaturiseIdentically) {
  for (const std::string scene : {"urban", "rural", "forest"}) {
    SimulatedScan s = simulate_scan(small(scene, 5, 1024));
    grid::GridSpec g{30.0f, 0.4f};
    grid::CellFeatures ref = grid::compute_cell_features_cpu(s.points, g);
    grid::CellFeaturePass pass(ctx(), g, s.points.size());
    pass.features().fill_bytes(0xff);
    pass.run(s.points);
    grid::CellFeatures got = pass.download();
    ASSERT_EQ(got.values.size(), ref.values.size());
    EXPECT_EQ(got.dropped_points, ref.dropped_points);
    EXPECT_GT(ref.dropped_points, 0u);
    for (size_t i = 0; i < ref.values.size(); ++i) {
      float r = ref.values[i], v = got.values[i];
      if (std::isnan(r)) {  // count_ratio without a count scale (and remission without any)
        ASSERT_TRUE(std::isnan(v)) << scene << " element " << i << ": " << v;
        continue;
      }
      if (i % size_t(ref.features) == 0)
        ASSERT_EQ(v, r) << scene << " count of cell " << i / size_t(ref.features);
      else
        ASSERT_LE(std::abs(v - r), 1e-5f * std::abs(r) + 1e-6f)
            << scene << " element " << i << ": " << v << " vs " << r;
    }
  }
}

}  // namespace
}  // namespace vkt::sim
