// SPDX-License-Identifier: Apache-2.0
// read_scan (issue 28 item 4): no-returns dropped and counted, the PCD fields ring, t and
// reflectivity, organised layouts (Ouster's rows x columns), write_scan, and the bad layouts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::string put(const std::string& dir, const std::string& name, const std::string& bytes) {
  write_file_bytes(dir + "/" + name, std::vector<uint8_t>(bytes.begin(), bytes.end()));
  return dir + "/" + name;
}

template <class T>
void append(std::string& s, T v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// The error's one line names the file and says what is wrong.
void expect_error(const std::string& path, const std::string& fragment, bool drop = false) {
  try {
    read_scan(path, drop);
    ADD_FAILURE() << path << ": no error";
  } catch (const std::runtime_error& e) {
    std::string what = e.what();
    EXPECT_EQ(what.rfind(path, 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Scan, NoReturnsAreDroppedAndCountedNotBinnedAtTheOrigin) {
  std::string dir = test::temp_dir("scan_no_returns");
  PointCloud c{{1, 2, 3, 0.5f}, {0, 0, 0, 0}, {kNaN, 1, 1, 0}, {4, 5, -1, 0.1f}, {0, 0, 0, 7}};
  write_point_cloud(dir + "/s.bin", c);
  Scan s = read_scan(dir + "/s.bin");
  ASSERT_EQ(s.points.size(), 2u);
  EXPECT_EQ(s.points[1].x, 4.0f);
  EXPECT_EQ(s.file_points, 5u);
  EXPECT_EQ(s.no_returns, 3u);
  EXPECT_TRUE(s.ring.empty());
  EXPECT_EQ(s.rows, 0u);
  // A point at the origin on one axis only is a return.
  write_point_cloud(dir + "/axis.bin", PointCloud{{0, 0, -1.5f, 0}});
  EXPECT_EQ(read_scan(dir + "/axis.bin").points.size(), 1u);
}

TEST(Scan, OusterPcdFieldsRingTAndReflectivity) {
  // The layout of Ouster's ROS driver: x y z (padding) intensity t reflectivity ring ambient
  // range, organised 2 rows (beams) x 3 columns, (0, 0, 0) for no return.
  std::string h =
      "VERSION 0.7\nFIELDS x y z _ intensity t reflectivity ring ambient range\n"
      "SIZE 4 4 4 1 4 4 2 1 2 4\nTYPE F F F U F U U U U U\nCOUNT 1 1 1 4 1 1 1 1 1 1\n"
      "WIDTH 3\nHEIGHT 2\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 6\nDATA binary\n";
  for (int i = 0; i < 6; ++i) {
    bool empty = i == 1 || i == 5;
    for (float v : {empty ? 0.0f : float(i + 1), empty ? 0.0f : 2.0f, empty ? 0.0f : -1.0f})
      append(h, v);
    append(h, uint32_t(0));  // padding
    append(h, float(100 * i));
    append(h, uint32_t(1000 * i));
    append(h, uint16_t(7 * i));
    append(h, uint8_t(i / 3 + 10));
    append(h, uint16_t(0));
    append(h, uint32_t(0));
  }
  Scan s = read_scan(put(test::temp_dir("scan_ouster"), "o.pcd", h));
  ASSERT_EQ(s.points.size(), 4u);
  EXPECT_EQ(s.no_returns, 2u);
  EXPECT_EQ(s.rows, 2u);
  EXPECT_EQ(s.cols, 3u);
  EXPECT_EQ(s.ring, (std::vector<uint16_t>{10, 10, 11, 11}));  // the field, not the row
  EXPECT_EQ(s.t, (std::vector<double>{0, 2000, 3000, 4000}));
  EXPECT_EQ(s.reflectivity, (std::vector<float>{0, 14, 21, 28}));
  EXPECT_EQ(s.points[3].intensity, 400.0f);
}

TEST(Scan, OrganisedNpyRowsAreTheRings) {
  std::string dir = test::temp_dir("scan_npy");
  std::vector<float> v(2 * 4 * 4, 0.0f);  // 2 beams x 4 columns, (0, 0, 0) but three
  for (int k : {0, 5, 7}) v[size_t(k) * 4] = float(k + 1), v[size_t(k) * 4 + 3] = 0.25f;
  write_npy<float>(dir + "/o.npy", v, {2, 4, 4});
  Scan s = read_scan(dir + "/o.npy");
  EXPECT_EQ(s.points.size(), 3u);
  EXPECT_EQ(s.no_returns, 5u);
  EXPECT_EQ(s.rows, 2u);
  EXPECT_EQ(s.cols, 4u);
  EXPECT_EQ(s.ring, (std::vector<uint16_t>{0, 1, 1}));
  // An organised PCD without a ring field: the row is the ring too.
  std::string pcd =
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 2\nHEIGHT 2\nDATA ascii\n"
      "1 1 1\n0 0 0\nnan nan nan\n2 2 2\n";
  Scan p = read_scan(put(dir, "o.pcd", pcd));
  EXPECT_EQ(p.ring, (std::vector<uint16_t>{0, 1}));
  EXPECT_EQ(p.no_returns, 2u);
}

TEST(Scan, WriteScanKeepsTheFieldsInPcdAndWhatItCanElsewhere) {
  std::string dir = test::temp_dir("scan_write");
  Scan s;
  s.points = {{1, 2, 3, 0.5f}, {4, 5, 6, 0.25f}};
  s.ring = {3, 60};
  s.t = {0.125, 1e8 + 1};
  s.reflectivity = {11, 12};
  write_scan(dir + "/s.pcd", s);
  Scan back = read_scan(dir + "/s.pcd");
  EXPECT_EQ(back.ring, s.ring);
  EXPECT_EQ(back.t, s.t);
  EXPECT_EQ(back.reflectivity, s.reflectivity);
  EXPECT_EQ(back.points[1].intensity, 0.25f);
  write_scan(dir + "/s.bin", s);  // KITTI .bin: x, y, z, intensity only
  Scan bin = read_scan(dir + "/s.bin");
  EXPECT_EQ(bin.points.size(), 2u);
  EXPECT_TRUE(bin.ring.empty() && bin.t.empty() && bin.reflectivity.empty());
}

TEST(Scan, BadLayoutsGetOneLineNamingTheFile) {
  std::string dir = test::temp_dir("scan_bad");
  write_point_cloud(dir + "/empty.bin", PointCloud{{0, 0, 0, 1}, {kNaN, 0, 0, 0}});
  expect_error(dir + "/empty.bin", "no returns: all 2 points");
  std::string ring =
      "FIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F F\nWIDTH 1\nDATA ascii\n1 1 1 3.5\n";
  expect_error(put(dir, "ring.pcd", ring), "ring 3.5");
  std::string negative =
      "FIELDS x y z ring\nSIZE 4 4 4 4\nTYPE F F F I\nWIDTH 1\nDATA ascii\n1 1 1 -2\n";
  expect_error(put(dir, "negative.pcd", negative), "not a beam number");
  std::vector<float> tall(2000 * 2 * 3, 1.0f);
  write_npy<float>(dir + "/tall.npy", tall, {2000, 2, 3});
  expect_error(dir + "/tall.npy", "stored transposed?");
  std::vector<float> five(2 * 3 * 5, 1.0f);
  write_npy<float>(dir + "/five.npy", five, {2, 3, 5});
  expect_error(dir + "/five.npy", "organised (rows, columns, 3 or 4)");
  write_point_cloud(dir + "/nan_i.bin", PointCloud{{1, 1, 1, kNaN}, {2, 2, 2, 0}});
  expect_error(dir + "/nan_i.bin", "NaN or infinite intensity");
  Scan dropped = read_scan(dir + "/nan_i.bin", true);
  EXPECT_EQ(dropped.points.size(), 1u);
  EXPECT_EQ(dropped.invalid, 1u);
  expect_error(put(dir, "none.pcd", "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 0\nDATA ascii\n"),
               "no points");
}

}  // namespace
}  // namespace vkt::io
