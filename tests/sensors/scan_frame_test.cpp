// SPDX-License-Identifier: Apache-2.0
// The scan's frame (issue 28 items 2 and 3): levelling to the ground plane, given against
// estimated values, the fallback, the expected returns per cell and the count scale, against
// simulated scans of every sensor.
#include "host/sensors/scan_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "host/grid/cell_features.h"
#include "host/sim/scan_sim.h"

namespace vkt::sensors {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A point `above` metres over the ground plane of a sensor `height` up with roll and pitch
// (the simulator's convention, as ground_plane_test): level frame -> sensor frame.
io::Point tilted(double x, double y, double above, double height, double roll, double pitch) {
  const double z = above - height, p = -pitch * kDeg, r = -roll * kDeg;
  const double x1 = x * std::cos(p) + z * std::sin(p), z1 = -x * std::sin(p) + z * std::cos(p);
  const double y2 = y * std::cos(r) - z1 * std::sin(r), z2 = y * std::sin(r) + z1 * std::cos(r);
  return {float(x1), float(y2), float(z2), 0.5f};
}

TEST(ScanFrame, LevelsAFreshRandomTiltToHeightsAboveTheGround) {
  const uint32_t seed = std::random_device{}();
  SCOPED_TRACE("seed " + std::to_string(seed));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> h(0.4, 2.5), t(-4.0, 4.0), xy(-30.0, 30.0),
      above(0.0, 2.0);
  const double height = h(rng), roll = t(rng), pitch = t(rng);
  io::PointCloud c;
  std::vector<double> truth;
  // 12,000 points over 60 x 60 m: about 1,500 in the 2-12 m ring the plane is found in (three
  // of every second point a bin; a real scan has tens of thousands there). With 2,000 most bins
  // held one point or none, a third of those above the ground, and 4 of 300 seeds lost the
  // plane (height off by up to 0.19 m); 12,000: 0 of 500.
  for (int k = 0; k < 12000; ++k) {
    const double a = k % 3 ? 0.0 : above(rng);  // ground, and points above it
    c.push_back(tilted(xy(rng), xy(rng), a, height, roll, pitch));
    truth.push_back(a);
  }
  SensorSetup given;
  given.height_m = height, given.roll_deg = roll, given.pitch_deg = pitch;
  ScanFrame f = find_scan_frame(c, {}, given);
  EXPECT_FALSE(f.estimated);
  std::vector<io::Point> out;
  level_to_ground(c, f, out);
  ASSERT_EQ(out.size(), c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    EXPECT_NEAR(out[k].z, truth[k], 2e-4) << k;  // a shear: x, y kept
    EXPECT_EQ(out[k].x, c[k].x);
    EXPECT_EQ(out[k].y, c[k].y);
  }
  // Estimated from the scan alone: the same plane within a few mm.
  ScanFrame e = find_scan_frame(c, {}, SensorSetup{});
  ASSERT_TRUE(e.estimated && e.plane.found);
  EXPECT_NEAR(e.height_m, height, 0.005);
  EXPECT_NEAR(e.roll_deg, roll, 0.1);
  EXPECT_NEAR(e.pitch_deg, pitch, 0.1);
  EXPECT_FALSE(e.fallback);
}

TEST(ScanFrame, GivenHeightWithEstimatedTiltAndTheFallback) {
  io::PointCloud c;
  for (int k = 0; k < 3000; ++k)
    c.push_back(tilted(2.0 + 0.01 * k, std::sin(k) * 10.0, 0.0, 1.5, 1.0, -2.0));
  SensorSetup s;
  s.height_m = 1.2;
  ScanFrame f = find_scan_frame(c, {}, s);
  EXPECT_TRUE(f.estimated);
  EXPECT_EQ(f.height_m, 1.2);
  EXPECT_NEAR(f.pitch_deg, -2.0, 0.2);
  // Nothing within the ground plane's bins (a wall of points 30 m away): level, at the fallback.
  io::PointCloud far;
  for (int k = 0; k < 500; ++k) far.push_back({15.0f, float(k) * 0.01f, -1.1f + 0.001f * k, 0});
  ScanFrame g = find_scan_frame(far, {}, SensorSetup{});
  EXPECT_FALSE(g.plane.found);
  EXPECT_TRUE(g.fallback);
  EXPECT_EQ(g.roll_deg, 0.0);
  EXPECT_NEAR(g.height_m, 1.1, 0.02);
  EXPECT_TRUE(find_scan_frame(io::PointCloud{}, {}, SensorSetup{}).fallback);
}

TEST(ScanFrame, BadSetupsAreRefused) {
  for (auto bad : {SensorSetup{"vlp99"}, SensorSetup{"auto", 0.0}, SensorSetup{"auto", 11.0},
                   SensorSetup{"auto", kUnset, 1.0, kUnset}, SensorSetup{"auto", kUnset, 50.0, 0.0},
                   SensorSetup{"auto", kUnset, 0.0, NAN}, SensorSetup{"auto", INFINITY}})
    EXPECT_THROW(bad.validate(), std::invalid_argument) << bad.sensor << " " << bad.height_m;
  EXPECT_NO_THROW((SensorSetup{"vlp16", 0.7, 1.0, -1.0}.validate()));
}

// The expected returns: the azimuth steps across the cell times the beams on its radial
// extent, at least one ring's. An HDL-64E at 1.73 m puts about 16 x 1 returns in a 0.5 m cell
// 10 m away; a VLP-16 at 0.7 m one ring's (its 1808 steps: 14 returns); none under the lowest
// beam.
TEST(ScanFrame, ExpectedReturnsFollowTheBeamLayout) {
  const SensorSpec& hdl = *find_sensor("hdl64e-s2");
  const SensorSpec& vlp = *find_sensor("vlp16");
  const double e10 = expected_ground_returns(hdl, 1.73, 10.0, 0.5);
  EXPECT_GT(e10, 8.0);
  EXPECT_LT(e10, 40.0);
  EXPECT_GT(expected_ground_returns(hdl, 1.73, 5.0, 0.5), e10);  // nearer: more
  EXPECT_NEAR(expected_ground_returns(vlp, 0.7, 10.0, 0.5),
              1808 * 0.5 / (2 * std::numbers::pi * 10), 1e-9);
  EXPECT_EQ(expected_ground_returns(vlp, 0.7, 1.0, 0.5), 0.0);  // under -15 degrees
  ScanFrame none;
  std::vector<float> t;
  count_scale_table(none, grid::GridSpec{20.0f, 0.5f}, t);
  ASSERT_EQ(t.size(), 1600u);
  EXPECT_TRUE(std::isnan(t[0]));
}

// What the count scale is for: on simulated scans of every sensor, at its own height, the
// median count_ratio of the simulator's road cells 5-30 m away (those a ring reaches) is about
// 1, where the counts of the same ground differ by several times between the sensors.
TEST(ScanFrame, CountRatioOfSimulatedRoadIsAboutOneOnEverySensor) {
  struct Case {
    const char* sensor;
    float height;
  };
  for (const Case& k : {Case{"hdl64e-s2", 1.73f}, Case{"hdl32e", 2.2f}, Case{"vlp16", 0.7f},
                        Case{"vlp32c", 1.9f}, Case{"os1-64", 1.3f}, Case{"os1-128", 1.0f}}) {
    sim::ScanSimOptions o;
    o.scene = "urban";
    o.seed = 5;
    o.sensor = k.sensor;
    o.sensor_height_m = k.height;
    sim::SimulatedScan s = sim::simulate_scan(o);
    const grid::GridSpec g;
    FramedScan f = frame_scan(s.points, {}, SensorSetup{}, g);
    ASSERT_NE(f.frame.sensor, nullptr) << k.sensor;
    EXPECT_EQ(f.frame.sensor->name, k.sensor);
    grid::CellFeatures cf = grid::compute_cell_features_cpu(f.points, g, f.count_scale);
    std::vector<float> ratio;
    for (int r = 0; r < cf.rows; ++r)
      for (int c = 0; c < cf.cols; ++c) {
        const float range = grid::cell_range(g, r, c);
        if (s.truth[size_t(r) * cf.cols + c] == 0 && cf.at(r, c, grid::kCount) > 0 &&
            range > 5.0f && range < 30.0f)
          ratio.push_back(cf.at(r, c, grid::kCountRatio));
      }
    ASSERT_GT(ratio.size(), 50u) << k.sensor;
    std::nth_element(ratio.begin(), ratio.begin() + ratio.size() / 2, ratio.end());
    const float median = ratio[ratio.size() / 2];
    EXPECT_GT(median, 0.5f) << k.sensor;
    EXPECT_LT(median, 2.0f) << k.sensor;
  }
}

// A stream's detection is reused until kEvery scans have passed, the point count moves by more
// than kCountChange or ring ids appear; find_scan_frame then copies it without detecting.
TEST(ScanFrame, StreamReusesTheDetectionUntilTheScansChange) {
  SensorRedetect r;
  EXPECT_EQ(r.reuse(1000, false), nullptr);  // the first scan detects
  SensorDetection d;
  d.closest = find_sensor("vlp16");
  d.matched = true;
  d.method = "elevation histogram";
  r.remember(d, 1000, false);
  for (int i = 1; i < SensorRedetect::kEvery; ++i) {
    const SensorDetection* k = r.reuse(1000 + size_t(i % 3) * 100, false);
    ASSERT_NE(k, nullptr) << i;
    EXPECT_EQ(k->closest, d.closest);
  }
  EXPECT_EQ(r.reuse(1000, false), nullptr);  // the kEvery-th scan detects again
  r.remember(d, 1000, false);
  EXPECT_EQ(r.reuse(1300, false), nullptr);  // 30 % more points
  EXPECT_EQ(r.reuse(700, false), nullptr);   // 30 % fewer
  EXPECT_EQ(r.reuse(1000, true), nullptr);   // ring ids appeared
  EXPECT_NE(r.reuse(1200, false), nullptr);  // 20 %: the same stream

  io::PointCloud c;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j)
      c.push_back(tilted(-15.0 + 0.5 * i, -15.0 + 0.5 * j, 0.0, 1.7, 0, 0));
  ScanFrame f = find_scan_frame(c, {}, SensorSetup{}, &d);
  EXPECT_TRUE(f.detected && f.detection_reused);
  EXPECT_EQ(f.sensor, find_sensor("vlp16"));  // the flat grid alone matches no sensor
  EXPECT_EQ(f.detection.method, "elevation histogram");
  ScanFrame g = find_scan_frame(c, {}, SensorSetup{});
  EXPECT_TRUE(g.detected && !g.detection_reused);
  EXPECT_NE(g.sensor, find_sensor("vlp16"));
}

}  // namespace
}  // namespace vkt::sensors
