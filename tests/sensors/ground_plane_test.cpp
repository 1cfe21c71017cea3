// SPDX-License-Identifier: Apache-2.0
// The ground plane from the scan (issue 28 item 2): synthetic planes with curbs, walls, slopes
// and clutter; simulated scans of known height and attitude; the real HDL-64E scans.
#include "host/sensors/ground_plane.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "host/sim/scan_sim.h"

namespace vkt::sensors {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Points of the plane seen from a sensor `height` above it, tilted by roll and pitch (the
// simulator's convention: sensor -> level frame is Ry(pitch) Rx(roll)), on 2..30 m rings.
io::Point sensor_point(double x, double y, double z, double roll_deg, double pitch_deg) {
  // Level -> sensor frame: Rx(-roll) Ry(-pitch).
  double p = -pitch_deg * kDeg, r = -roll_deg * kDeg;
  double x1 = x * std::cos(p) + z * std::sin(p), z1 = -x * std::sin(p) + z * std::cos(p);
  double y2 = y * std::cos(r) - z1 * std::sin(r), z2 = y * std::sin(r) + z1 * std::cos(r);
  return {float(x1), float(y2), float(z2), 0.5f};
}

io::PointCloud tilted_ground(double height, double roll_deg, double pitch_deg, bool clutter) {
  io::PointCloud c;
  for (int ring = 0; ring < 40; ++ring) {
    double range = 2.0 + 0.7 * ring;
    for (int a = 0; a < 720; ++a) {
      double az = 2 * std::numbers::pi * a / 720, x = range * std::cos(az),
             y = range * std::sin(az);
      double z = -height + 0.01 * std::sin(7 * az + ring);  // 1 cm of texture
      if (clutter) {
        if (y > 4.0) z += 0.15;                          // a sidewalk behind a curb, left
        if (x > 8.0 && x < 8.3) z += 0.5 + 0.05 * ring;  // a wall ahead (its face)
        if (x < -6.0 && std::abs(y) < 3.0) z += 0.8;     // a car behind
        if (y < -9.0) z += 0.3 * (-y - 9.0);             // an embankment, right
      }
      c.push_back(sensor_point(x, y, z, roll_deg, pitch_deg));
    }
  }
  return c;
}

TEST(GroundPlane, ATiltedPlaneIsFoundToAMillimetreAndAHundredthOfADegree) {
  for (auto [h, roll, pitch] :
       {std::tuple{1.73, 0.0, 0.0}, std::tuple{0.5, 2.0, -1.5}, std::tuple{2.5, -4.0, 6.0}}) {
    GroundPlane g = estimate_ground_plane(tilted_ground(h, roll, pitch, false));
    ASSERT_TRUE(g.found);
    EXPECT_NEAR(g.height_m, h, 0.005);
    EXPECT_NEAR(g.roll_deg, roll, 0.05);
    EXPECT_NEAR(g.pitch_deg, pitch, 0.05);
  }
}

TEST(GroundPlane, CurbsWallsCarsAndEmbankmentsDoNotMoveIt) {
  GroundPlane g = estimate_ground_plane(tilted_ground(1.73, 1.0, -2.0, true));
  ASSERT_TRUE(g.found);
  EXPECT_NEAR(g.height_m, 1.73, 0.02);
  EXPECT_NEAR(g.roll_deg, 1.0, 0.2);
  EXPECT_NEAR(g.pitch_deg, -2.0, 0.2);
  EXPECT_LT(g.support, g.bins);  // the sidewalk's and the embankment's bins were left out
}

TEST(GroundPlane, TooFewPointsFindNothing) {
  io::PointCloud few{{3, 0, -1.7f, 0}, {0, 4, -1.7f, 0}, {-5, 1, -1.7f, 0}};
  GroundPlane g = estimate_ground_plane(few);
  EXPECT_FALSE(g.found);
  EXPECT_TRUE(std::isnan(g.height_m));
  EXPECT_FALSE(estimate_ground_plane({}).found);
}

// Simulated scans of known height and attitude. The height is set above the raster's ground at
// the origin, while the estimate is the plane of the ground 2-12 m around: equal on the urban
// streets, up to ~0.25 m and ~1 deg apart on the rural and forest hills (a hilltop or a slope:
// no plane is the ground there), so those get wider bounds.
TEST(GroundPlane, SimulatedScansOfKnownHeightAndAttitude) {
  struct Case {
    const char* scene;
    const char* sensor;
    float height;
    uint64_t seed;
  };
  for (const Case& c : {Case{"urban", "hdl64e-s2", 1.73f, 1}, Case{"rural", "vlp16", 0.8f, 2},
                        Case{"rural", "os1-64", 1.3f, 3}, Case{"forest", "hdl32e", 2.5f, 4},
                        Case{"urban", "os1-128", 1.0f, 5}, Case{"rural", "vlp32c", 1.9f, 6}}) {
    sim::ScanSimOptions o;
    o.scene = c.scene;
    o.sensor = c.sensor;
    o.sensor_height_m = c.height;
    o.seed = c.seed;
    o.attitude_sigma_deg = 2.0f;
    o.grid = {40.0f, 0.5f};
    o.azimuth_steps = 1024;
    sim::SimulatedScan s = sim::simulate_scan(o);
    GroundPlane g = estimate_ground_plane(s.points);
    ASSERT_TRUE(g.found) << c.scene << " " << c.sensor;
    const bool street = std::string(c.scene) == "urban";
    EXPECT_NEAR(g.height_m, c.height, street ? 0.05 : 0.3) << c.scene << " " << c.sensor;
    EXPECT_NEAR(g.roll_deg, s.roll_deg, street ? 0.5 : 1.5) << c.scene << " " << c.sensor;
    EXPECT_NEAR(g.pitch_deg, s.pitch_deg, street ? 0.5 : 1.5) << c.scene << " " << c.sensor;
  }
}

std::string real_dir() {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  return std::string(src ? src : ".") + "/../shared/data/real/semantickitti/sequences";
}

// KITTI's HDL-64E is about 1.73 m above the road, within a few degrees of level (the README of
// ../shared/data/real: road points within 20 m lie 1.64-1.81 m below the sensor by sequence;
// sequence 08's two scans come out at 2.1-2.5 deg of roll: perf/results/sensors.md).
TEST(GroundPlane, RealHdl64eScansAreAbout173mUpAndNearlyLevel) {
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << real_dir() << " is absent (real scans live in ../shared/data/real)";
  int scans = 0;
  for (const auto& seq : std::filesystem::directory_iterator(real_dir())) {
    for (const char* frame : {"000000.bin", "000005.bin"}) {
      std::string path = seq.path().string() + "/velodyne/" + frame;
      if (!std::filesystem::exists(path)) continue;
      GroundPlane g = estimate_ground_plane(io::read_point_cloud(path));
      ASSERT_TRUE(g.found) << path;
      EXPECT_NEAR(g.height_m, 1.73, 0.15) << path;
      EXPECT_LT(std::abs(g.roll_deg), 3.0) << path;
      EXPECT_LT(std::abs(g.pitch_deg), 3.0) << path;
      ++scans;
    }
  }
  EXPECT_EQ(scans, 16);
}

// The default stride (every 2nd point into the bins and the refit) against every point, on all
// the real scans held (24: KITTI sequences 00-10's velodyne/*.bin): within 1 cm and 0.1 deg.
TEST(GroundPlane, SubsampledPlaneMatchesFullOnRealScans) {
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << real_dir() << " is absent (real scans live in ../shared/data/real)";
  ASSERT_GT(GroundPlaneOptions{}.stride, 1);
  GroundPlaneOptions every;
  every.stride = 1;
  int scans = 0;
  double dh = 0, dr = 0, dp = 0;
  for (const auto& seq : std::filesystem::directory_iterator(real_dir())) {
    const std::filesystem::path dir = seq.path() / "velodyne";
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& f : std::filesystem::directory_iterator(dir)) {
      if (f.path().extension() != ".bin") continue;
      const io::PointCloud c = io::read_point_cloud(f.path().string());
      const GroundPlane full = estimate_ground_plane(c, every), sub = estimate_ground_plane(c);
      ASSERT_TRUE(full.found && sub.found) << f.path();
      EXPECT_NEAR(sub.height_m, full.height_m, 0.01) << f.path();
      EXPECT_NEAR(sub.roll_deg, full.roll_deg, 0.1) << f.path();
      EXPECT_NEAR(sub.pitch_deg, full.pitch_deg, 0.1) << f.path();
      dh = std::max(dh, std::abs(sub.height_m - full.height_m));
      dr = std::max(dr, std::abs(sub.roll_deg - full.roll_deg));
      dp = std::max(dp, std::abs(sub.pitch_deg - full.pitch_deg));
      ++scans;
    }
  }
  EXPECT_GE(scans, 16);
  std::printf(
      "stride %d vs 1 over %d real scans: max |dh| %.4f m, |droll| %.4f deg, "
      "|dpitch| %.4f deg\n",
      GroundPlaneOptions{}.stride, scans, dh, dr, dp);
}

}  // namespace
}  // namespace vkt::sensors
