// SPDX-License-Identifier: Apache-2.0
// Point-cloud formats: round trips through every writer, hand-written PCD variants (field
// order, types, counts, ascii, binary_compressed), and every bad-input case of issue 3.
#include "host/io/point_cloud.h"

#include <gtest/gtest.h>
#include <lzf.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

PointCloud random_cloud(size_t n, uint32_t seed) {
  auto v = test::random_floats(n * 4, seed, -60.0f, 60.0f);
  PointCloud c(n);
  std::memcpy(c.data(), v.data(), n * 16);
  return c;
}

void expect_same(const PointCloud& a, const PointCloud& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x, b[i].x) << i;
    ASSERT_EQ(a[i].y, b[i].y) << i;
    ASSERT_EQ(a[i].z, b[i].z) << i;
    ASSERT_EQ(a[i].intensity, b[i].intensity) << i;
  }
}

std::string put(const std::string& dir, const std::string& name, const std::string& bytes) {
  write_file_bytes(dir + "/" + name, std::vector<uint8_t>(bytes.begin(), bytes.end()));
  return dir + "/" + name;
}

void expect_error(const std::string& path, const std::string& fragment, bool drop = false) {
  try {
    read_point_cloud(path, drop);
    FAIL() << "no error for " << path;
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  }
}

TEST(PointCloud, RoundTripsEveryFormat) {
  std::string dir = test::temp_dir("pc_rt");
  PointCloud c = random_cloud(1237, 3);
  for (const char* name : {"/a.bin", "/a.pcd", "/a.npy"}) {
    write_point_cloud(dir + name, c);
    expect_same(read_point_cloud(dir + name), c);
  }
  write_pcd(dir + "/ascii.pcd", c, PcdEncoding::Ascii);
  expect_same(read_point_cloud(dir + "/ascii.pcd"), c);
  write_pcd(dir + "/lzf.pcd", c, PcdEncoding::BinaryCompressed);
  expect_same(read_point_cloud(dir + "/lzf.pcd"), c);
}

TEST(PointCloud, NpyWithThreeColumns) {
  std::string dir = test::temp_dir("pc_npy3");
  std::vector<float> xyz = {1, 2, 3, 4, 5, 6};
  write_npy<float>(dir + "/p.npy", xyz, {2, 3});
  PointCloud c = read_point_cloud(dir + "/p.npy");
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].x, 4);
  EXPECT_EQ(c[1].z, 6);
  EXPECT_EQ(c[1].intensity, 0);
}

TEST(PointCloud, PcdAnyFieldOrderTypesAndCounts) {
  std::string dir = test::temp_dir("pc_pcd");
  // intensity as uint8, z as double, an rgb field with COUNT 3 in between, y before x.
  std::string h =
      "# comment\nVERSION .7\nFIELDS intensity z rgb y x\nSIZE 1 8 4 4 4\nTYPE U F U F F\nCOUNT 1 "
      "1 3 1 1\n"
      "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n";
  std::string data;
  auto add = [&](const void* p, size_t n) { data.append(static_cast<const char*>(p), n); };
  for (int i = 0; i < 2; ++i) {
    uint8_t inten = uint8_t(10 + i);
    double z = -1.5 - i;
    uint32_t rgb[3] = {7, 8, 9};
    float y = 2.0f + float(i), x = 3.0f + float(i);
    add(&inten, 1), add(&z, 8), add(rgb, 12), add(&y, 4), add(&x, 4);
  }
  PointCloud c = read_point_cloud(put(dir, "b.pcd", h + data));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[1].x, 4.0f);
  EXPECT_EQ(c[1].y, 3.0f);
  EXPECT_EQ(c[1].z, -2.5f);
  EXPECT_EQ(c[1].intensity, 11.0f);

  std::string ascii =
      "VERSION 0.7\nFIELDS y x z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n";
  c = read_point_cloud(put(dir, "a.pcd", ascii));
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].x, 2);
  EXPECT_EQ(c[0].y, 1);
  EXPECT_EQ(c[1].z, 6);
  EXPECT_EQ(c[1].intensity, 0);
}

TEST(PointCloud, DropInvalidCountsAndKeepsTheRest) {
  std::string dir = test::temp_dir("pc_nan");
  PointCloud c = random_cloud(10, 4);
  c[2].x = std::numeric_limits<float>::quiet_NaN();
  c[7].z = std::numeric_limits<float>::infinity();
  write_point_cloud(dir + "/n.bin", c);
  expect_error(dir + "/n.bin", "point 2 has a NaN or infinite value");
  size_t dropped = 0;
  PointCloud kept = read_point_cloud(dir + "/n.bin", true, &dropped);
  EXPECT_EQ(dropped, 2u);
  ASSERT_EQ(kept.size(), 8u);
  EXPECT_EQ(kept[2].x, c[3].x);
  PointCloud all_bad(3, Point{NAN, 0, 0, 0});
  write_point_cloud(dir + "/allbad.pcd", all_bad);
  expect_error(dir + "/allbad.pcd", "no valid points", true);
  put(dir, "nan.pcd",
      "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA ascii\nnan 1 2\n");
  expect_error(dir + "/nan.pcd", "NaN");
}

TEST(PointCloud, BadInputGivesOneClearError) {
  std::string dir = test::temp_dir("pc_bad");
  expect_error(dir + "/missing.bin", "cannot open");
  expect_error(put(dir, "x.xyz", "1 2 3"), "unknown point-cloud extension");
  expect_error(put(dir, "empty.bin", ""), "no points");
  expect_error(put(dir, "odd.bin", std::string(20, 'a')), "not a multiple of 16");
  PointCloud c = random_cloud(50, 5);
  write_point_cloud(dir + "/ok.pcd", c);
  auto bytes = read_file_bytes(dir + "/ok.pcd");
  bytes.resize(bytes.size() - 10);
  write_file_bytes(dir + "/cut.pcd", bytes);
  expect_error(dir + "/cut.pcd", "truncated PCD binary data");
  write_pcd(dir + "/lzf.pcd", c, PcdEncoding::BinaryCompressed);
  bytes = read_file_bytes(dir + "/lzf.pcd");
  bytes.resize(bytes.size() - 10);
  write_file_bytes(dir + "/cutlzf.pcd", bytes);
  expect_error(dir + "/cutlzf.pcd", "truncated PCD binary_compressed");
  bytes = read_file_bytes(dir + "/lzf.pcd");
  for (size_t i = bytes.size() - 40; i < bytes.size(); ++i) bytes[i] ^= 0x5a;
  write_file_bytes(dir + "/corrupt.pcd", bytes);
  expect_error(dir + "/corrupt.pcd", "LZF");

  const std::string xyz = "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  expect_error(put(dir, "nodata.pcd", xyz + "WIDTH 1\nPOINTS 1\n"), "ends before its DATA line");
  expect_error(
      put(dir, "noz.pcd", "FIELDS x y\nSIZE 4 4\nTYPE F F\nWIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n"),
      "no field 'z'");
  expect_error(put(dir, "type.pcd",
                   "FIELDS x y z\nSIZE 4 4 2\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA binary\n" +
                       std::string(10, 'a')),
               "unsupported TYPE F with SIZE 2");
  expect_error(put(dir, "typeq.pcd",
                   "FIELDS x y z\nSIZE 4 4 4\nTYPE F F Q\nWIDTH 1\nPOINTS 1\nDATA binary\n"),
               "unsupported TYPE 'Q'");
  expect_error(
      put(dir, "size.pcd", "FIELDS x y z\nSIZE 4 4\nTYPE F F F\nWIDTH 1\nPOINTS 1\nDATA binary\n"),
      "SIZE has 2 entries");
  expect_error(put(dir, "wh.pcd", xyz + "WIDTH 3\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n"),
               "POINTS = 2");
  expect_error(put(dir, "short.pcd", xyz + "WIDTH 2\nPOINTS 2\nDATA ascii\n1 2 3\n4 5\n"),
               "truncated PCD ascii");
  expect_error(put(dir, "long.pcd", xyz + "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2 3\n4 5 6\n"),
               "more data than");
  expect_error(put(dir, "word.pcd", xyz + "WIDTH 1\nPOINTS 1\nDATA ascii\n1 two 3\n"),
               "bad number 'two'");
  expect_error(put(dir, "enc.pcd", xyz + "WIDTH 1\nPOINTS 1\nDATA zip\n"),
               "not ascii, binary or binary_compressed");
  expect_error(put(dir, "zero.pcd", xyz + "WIDTH 0\nPOINTS 0\nDATA binary\n"), "no points");
  std::vector<float> flat = {1, 2};
  write_npy<float>(dir + "/shape.npy", flat, {1, 2});
  expect_error(dir + "/shape.npy", "expected (N, 3) or (N, 4)");
  std::vector<double> d = {1, 2, 3};
  write_npy<double>(dir + "/dtype.npy", d, {1, 3});
  expect_error(dir + "/dtype.npy", "expected f4");
  write_npy<float>(dir + "/none.npy", std::vector<float>{}, {0, 4});
  expect_error(dir + "/none.npy", "no points");
}

}  // namespace
}  // namespace vkt::io
