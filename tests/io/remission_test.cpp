// SPDX-License-Identifier: Apache-2.0
// Remission on KITTI's 0..1 scale whatever the lidar (host/io/remission.h; issue 28 item 3).
#include "host/io/remission.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace vkt {
namespace {

io::PointCloud cloud_with(std::vector<float> intensity) {
  io::PointCloud c;
  for (size_t i = 0; i < intensity.size(); ++i) c.push_back({float(i) + 1, 2, -1, intensity[i]});
  return c;
}

TEST(Remission, KittiScaleIsLeftByteForByte) {
  io::PointCloud c = cloud_with({0.0f, 0.31f, 0.99f, 1.0f});
  const io::PointCloud before = c;
  io::RemissionScale s = io::normalise_remission(c);
  EXPECT_EQ(s.source, "intensity");
  EXPECT_EQ(s.input, "0-1");
  EXPECT_EQ(s.divisor, 1.0f);
  EXPECT_EQ(s.input_max, 1.0f);
  EXPECT_EQ(std::memcmp(c.data(), before.data(), c.size() * sizeof(io::Point)), 0);
}

TEST(Remission, VelodyneEightBitIntensityIsDividedBy255) {
  io::PointCloud c = cloud_with({0.0f, 1.0f, 51.0f, 255.0f});
  io::RemissionScale s = io::normalise_remission(c);
  EXPECT_EQ(s.input, "0-255");
  EXPECT_EQ(s.divisor, 255.0f);
  EXPECT_EQ(s.input_max, 255.0f);
  EXPECT_FLOAT_EQ(c[1].intensity, 1.0f / 255.0f);
  EXPECT_FLOAT_EQ(c[2].intensity, 0.2f);
  EXPECT_FLOAT_EQ(c[3].intensity, 1.0f);
  EXPECT_EQ(c[2].x, 3.0f);  // x, y, z untouched
  // Just above 1 is already the 8-bit scale (a 0..255 scan of dark ground).
  io::PointCloud d = cloud_with({0.0f, 2.0f});
  EXPECT_EQ(io::normalise_remission(d).input, "0-255");
}

TEST(Remission, SixteenBitCountsAreDividedBy65535) {
  io::PointCloud c = cloud_with({12.0f, 300.0f, 65535.0f});
  io::RemissionScale s = io::normalise_remission(c);
  EXPECT_EQ(s.input, "0-65535");
  EXPECT_EQ(s.divisor, 65535.0f);
  EXPECT_FLOAT_EQ(c[2].intensity, 1.0f);
  EXPECT_FLOAT_EQ(c[1].intensity, 300.0f / 65535.0f);
}

TEST(Remission, OusterReflectivityReplacesItsPhotonCountIntensity) {
  io::PointCloud c = cloud_with({900.0f, 2500.0f, 40.0f});  // signal photons
  std::vector<float> refl{10.0f, 100.0f, 255.0f};           // the 8-bit calibrated field
  io::RemissionScale s = io::normalise_remission(c, refl);
  EXPECT_EQ(s.source, "reflectivity");
  EXPECT_EQ(s.input, "0-255");
  EXPECT_FLOAT_EQ(c[0].intensity, 10.0f / 255.0f);
  EXPECT_FLOAT_EQ(c[2].intensity, 1.0f);
  // The first firmware's 16-bit field.
  io::PointCloud d = cloud_with({1, 2});
  std::vector<float> wide{100.0f, 4000.0f};
  io::RemissionScale w = io::normalise_remission(d, wide);
  EXPECT_EQ(w.source, "reflectivity");
  EXPECT_EQ(w.input, "0-65535");
  EXPECT_FLOAT_EQ(d[1].intensity, 4000.0f / 65535.0f);
  // A reflectivity of zeros everywhere (a driver that leaves it empty) is no reflectivity.
  io::PointCloud e = cloud_with({0.2f, 0.4f});
  std::vector<float> zeros{0.0f, 0.0f};
  io::RemissionScale z = io::normalise_remission(e, zeros);
  EXPECT_EQ(z.source, "intensity");
  EXPECT_EQ(z.input, "0-1");
  EXPECT_FLOAT_EQ(e[1].intensity, 0.4f);
}

TEST(Remission, ReflectivityOfAnotherLengthIsIgnored) {
  io::PointCloud c = cloud_with({10.0f, 20.0f});
  std::vector<float> refl{5.0f};
  io::RemissionScale s = io::choose_remission_scale(c, refl);
  EXPECT_EQ(s.source, "intensity");
  EXPECT_EQ(s.input, "0-255");
}

}  // namespace
}  // namespace vkt
