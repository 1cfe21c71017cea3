// SPDX-License-Identifier: Apache-2.0
// The sensor table (issue 28 item 1) and `--sensor auto`'s detection.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <set>

#include "host/io/point_cloud.h"
#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"

namespace vkt::sensors {
namespace {

// Every beam at `steps` azimuths, on a cylinder 5..40 m away (the range varies with the
// azimuth, so nothing depends on one distance); beams above `max_elevation` see only sky.
struct Synthetic {
  io::PointCloud points;
  std::vector<uint16_t> rings;
};
Synthetic synthetic_scan(const SensorSpec& s, int steps, float max_elevation = 90.0f) {
  Synthetic out;
  for (int a = 0; a < steps; ++a) {
    float az = 2 * std::numbers::pi_v<float> * float(a) / float(steps);
    float range = 5.0f + 35.0f * (0.5f + 0.5f * std::sin(3.0f * az));
    for (size_t b = 0; b < s.elevations_deg.size(); ++b) {
      float e = s.elevations_deg[b] * std::numbers::pi_v<float> / 180.0f;
      if (s.elevations_deg[b] > max_elevation) continue;
      out.points.push_back({range * std::cos(e) * std::cos(az), range * std::cos(e) * std::sin(az),
                            range * std::sin(e), 0.5f});
      out.rings.push_back(uint16_t(b));
    }
  }
  return out;
}

// The name detection gives: the S3 is given the S2's layout, so it is told as the S2.
std::string detectable_name(const SensorSpec& s) {
  return s.name == "hdl64e-s3" ? "hdl64e-s2" : s.name;
}

TEST(SensorTable, BeamsSpanTheDataSheetsFields) {
  struct Field {
    const char* name;
    int beams;
    float low, high;
  };
  for (const Field& f :
       {Field{"hdl64e-s2", 64, -24.85f, 4.97f}, Field{"hdl64e-s3", 64, -24.85f, 4.97f},
        Field{"hdl32e", 32, -30.67f, 10.67f}, Field{"vlp16", 16, -15.0f, 15.0f},
        Field{"vlp32c", 32, -25.0f, 15.0f}, Field{"os1-64", 64, -16.6f, 16.6f},
        Field{"os1-128", 128, -22.5f, 22.5f}}) {
    const SensorSpec* s = find_sensor(f.name);
    ASSERT_NE(s, nullptr) << f.name;
    EXPECT_EQ(s->beams(), f.beams) << f.name;
    EXPECT_NEAR(s->elevation_min_deg(), f.low, 0.01) << f.name;
    EXPECT_NEAR(s->elevation_max_deg(), f.high, 0.01) << f.name;
    std::set<float> distinct(s->elevations_deg.begin(), s->elevations_deg.end());
    EXPECT_EQ(int(distinct.size()), f.beams) << f.name << ": two beams at one elevation";
    EXPECT_GE(s->azimuth_steps, 1024) << f.name;
  }
  EXPECT_EQ(find_sensor("hdl-64"), nullptr);
  EXPECT_EQ(sensor_table().size(), 7u);
  EXPECT_EQ(sensor_names(), "hdl64e-s2, hdl64e-s3, hdl32e, vlp16, vlp32c, os1-64, os1-128");
}

TEST(SensorDetect, TellsEachSensorFromItsBeamsWithAndWithoutRings) {
  for (const SensorSpec& s : sensor_table()) {
    Synthetic scan = synthetic_scan(s, 720);
    SensorDetection by_histogram = detect_sensor(scan.points);
    ASSERT_NE(by_histogram.closest, nullptr) << s.name;
    EXPECT_EQ(by_histogram.closest->name, detectable_name(s)) << s.name;
    EXPECT_TRUE(by_histogram.matched) << s.name << " " << by_histogram.match_distance;
    // The HDL-64E's closest beams (0.17-0.2 deg apart) fall into one peak.
    EXPECT_NEAR(int(by_histogram.beams_deg.size()), s.beams(), 4) << s.name;
    EXPECT_EQ(by_histogram.method, "elevation histogram");
    SensorDetection by_ring = detect_sensor(scan.points, scan.rings);
    ASSERT_NE(by_ring.closest, nullptr) << s.name;
    EXPECT_EQ(by_ring.closest->name, detectable_name(s)) << s.name;
    EXPECT_EQ(int(by_ring.beams_deg.size()), s.beams()) << s.name;
    EXPECT_EQ(by_ring.method, "ring field");
  }
}

TEST(SensorDetect, UpwardBeamsThatSeeOnlySkyDoNotChangeTheAnswer) {
  for (const SensorSpec& s : sensor_table()) {
    Synthetic scan = synthetic_scan(s, 720, 3.0f);  // open country: nothing above +3 deg
    SensorDetection d = detect_sensor(scan.points);
    ASSERT_NE(d.closest, nullptr) << s.name;
    EXPECT_EQ(d.closest->name, detectable_name(s)) << s.name << " " << d.match_distance;
  }
}

TEST(SensorDetect, NoPointsOrOnlyNearPointsGiveNoSensor) {
  io::PointCloud near{{1, 0, -0.5f, 0}, {0.5f, 0.5f, -1, 0}};
  SensorDetection d = detect_sensor(near);
  EXPECT_EQ(d.closest, nullptr);
  EXPECT_FALSE(d.matched);
  EXPECT_TRUE(d.beams_deg.empty());
  EXPECT_EQ(detect_sensor({}).closest, nullptr);
}

TEST(SensorDetect, ElevationsSpreadEvenlyMatchNoSensor) {
  io::PointCloud spread;  // no beams: elevations uniform over the HDL-64E's field
  uint64_t state = 12345;
  auto uniform = [&] {  // splitmix64's step, as a float in [0, 1)
    state += 0x9E3779B97F4A7C15ull;
    uint64_t z = (state ^ (state >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return float((z ^ (z >> 31)) >> 40) / float(1 << 24);
  };
  for (int i = 0; i < 100000; ++i) {
    float a = 6.2831853f * uniform(), e = (-25.0f + 30.0f * uniform()) * 0.01745329f;
    float r = 5.0f + 40.0f * uniform();
    spread.push_back(
        {r * std::cos(e) * std::cos(a), r * std::cos(e) * std::sin(a), r * std::sin(e), 0});
  }
  SensorDetection d = detect_sensor(spread);
  EXPECT_FALSE(d.matched) << d.beams_deg.size() << " beams, " << d.match_distance;
}

std::string real_dir() {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  return std::string(src ? src : ".") + "/../shared/data/real/semantickitti/sequences";
}

TEST(SensorDetect, RealHdl64eScansAreToldAsTheHdl64e) {
  if (!std::filesystem::is_directory(real_dir()))
    GTEST_SKIP() << real_dir() << " is absent (real scans live in ../shared/data/real)";
  int scans = 0;
  for (const auto& seq : std::filesystem::directory_iterator(real_dir())) {
    for (const char* frame : {"000000.bin", "000005.bin"}) {
      std::string path = seq.path().string() + "/velodyne/" + frame;
      if (!std::filesystem::exists(path)) continue;
      SensorDetection d = detect_sensor(io::read_point_cloud(path));
      ASSERT_NE(d.closest, nullptr) << path;
      EXPECT_EQ(d.closest->name, "hdl64e-s2")
          << path << " " << d.beams_deg.size() << " beams, " << d.match_distance;
      EXPECT_TRUE(d.matched) << path << " " << d.match_distance;
      ++scans;
    }
  }
  EXPECT_EQ(scans, 16);
}

}  // namespace
}  // namespace vkt::sensors
