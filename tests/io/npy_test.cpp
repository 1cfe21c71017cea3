// SPDX-License-Identifier: Apache-2.0
// .npy round trips and every malformed-file case: one clear error naming the file.
#include "host/io/npy.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

std::string write_raw(const std::string& dir, const std::string& name,
                      const std::vector<uint8_t>& bytes) {
  std::string path = dir + "/" + name;
  write_file_bytes(path, bytes);
  return path;
}

// An .npy v1 file with a hand-written header (padded to 64 bytes) followed by `data_bytes` bytes.
std::vector<uint8_t> npy_bytes(const std::string& dict, size_t data_bytes, int version = 1) {
  std::string header = dict;
  size_t prefix = version == 1 ? 10 : 12;
  while ((prefix + header.size() + 1) % 64) header.push_back(' ');
  header.push_back('\n');
  std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', uint8_t(version), 0};
  out.push_back(uint8_t(header.size()));
  out.push_back(uint8_t(header.size() >> 8));
  if (version != 1) out.insert(out.end(), {0, 0});
  out.insert(out.end(), header.begin(), header.end());
  for (size_t i = 0; i < data_bytes; ++i) out.push_back(uint8_t(i * 37 + 11));
  return out;
}

template <class T>
void expect_round_trip(const std::vector<T>& values, const std::vector<size_t>& shape) {
  std::string path = test::temp_dir("npy_round_trip") + "/a.npy";
  write_npy<T>(path, values, shape);
  std::vector<size_t> got_shape;
  auto got = read_npy_as<T>(path, &got_shape);
  EXPECT_EQ(got_shape, shape);
  EXPECT_EQ(got, values);
  NpyArray raw = read_npy(path);
  EXPECT_EQ(raw.dtype, npy_dtype<T>());
  EXPECT_EQ(raw.count(), values.size());
}

TEST(Npy, RoundTripsEveryDtype) {
  auto f = test::random_floats(3 * 5 * 7, 11);
  expect_round_trip<float>(f, {3, 5, 7});
  std::vector<double> d(f.begin(), f.end());
  for (auto& v : d) v = v * 1e-3 + 1e-12;
  expect_round_trip<double>(d, {105});
  auto u = test::random_uints(64, 12);
  std::vector<int32_t> i(u.begin(), u.end());
  expect_round_trip<int32_t>(i, {8, 8});
  std::vector<uint8_t> b;
  for (auto v : u) b.push_back(uint8_t(v));
  expect_round_trip<uint8_t>(b, {2, 4, 8});
}

TEST(Npy, RoundTripsEmptyAndZeroDimensional) {
  expect_round_trip<float>({}, {0, 4});
  expect_round_trip<float>({2.5f}, {});
}

TEST(Npy, HeaderIsNumpyCompatible) {
  std::string path = test::temp_dir("npy_header") + "/a.npy";
  std::vector<float> v = {1, 2, 3};
  write_npy<float>(path, v, {3});
  auto bytes = read_file_bytes(path);
  std::string text(bytes.begin(), bytes.end());
  EXPECT_NE(text.find("{'descr': '<f4', 'fortran_order': False, 'shape': (3,), }"),
            std::string::npos);
  size_t header_len = bytes[8] | bytes[9] << 8;
  EXPECT_EQ((10 + header_len) % 64, 0u);
  EXPECT_EQ(bytes.size(), 10 + header_len + 12);
}

TEST(Npy, ReadsVersion2AndOtherKeyOrders) {
  std::string dir = test::temp_dir("npy_v2");
  auto path = write_raw(
      dir, "v2.npy", npy_bytes("{'shape': (2, 3), 'fortran_order': False, 'descr': '<i4'}", 24, 2));
  std::vector<size_t> shape;
  auto v = read_npy_as<int32_t>(path, &shape);
  EXPECT_EQ(shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(v.size(), 6u);
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    read_npy(path);
    FAIL() << "no error for " << path;
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(Npy, BadFilesGiveOneClearError) {
  std::string dir = test::temp_dir("npy_bad");
  expect_error(dir + "/missing.npy", "cannot open");
  expect_error(write_raw(dir, "empty.npy", {}), "bad magic");
  expect_error(write_raw(dir, "magic.npy", {'P', 'K', 3, 4, 0, 0, 0, 0, 0, 0, 0, 0}), "bad magic");
  auto good = npy_bytes("{'descr': '<f4', 'fortran_order': False, 'shape': (4, 3), }", 48);
  std::vector<uint8_t> truncated_header(good.begin(), good.begin() + 30);
  expect_error(write_raw(dir, "th.npy", truncated_header), "truncated .npy header");
  std::vector<uint8_t> truncated_data(good.begin(), good.end() - 5);
  expect_error(write_raw(dir, "td.npy", truncated_data), "truncated data");
  auto extra = good;
  extra.push_back(0);
  expect_error(write_raw(dir, "extra.npy", extra), "needs 48 data bytes but the file has 49");
  expect_error(
      write_raw(dir, "dtype.npy",
                npy_bytes("{'descr': '<c8', 'fortran_order': False, 'shape': (2,), }", 16)),
      "unsupported dtype");
  expect_error(write_raw(dir, "be.npy",
                         npy_bytes("{'descr': '>f4', 'fortran_order': False, 'shape': (2,), }", 8)),
               "big-endian");
  expect_error(write_raw(dir, "fo.npy",
                         npy_bytes("{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }", 8)),
               "Fortran");
  expect_error(write_raw(dir, "dict.npy", npy_bytes("{'descr': '<f4', 'shape': (2,), }", 8)),
               "malformed");
  expect_error(
      write_raw(dir, "garbage.npy", npy_bytes("{'descr': '<f4', 'fortran_order': Maybe}", 8)),
      "malformed");
  expect_error(
      write_raw(
          dir, "huge.npy",
          npy_bytes("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,), }",
                    8)),
      "malformed");
  expect_error(write_raw(dir, "ver.npy", {0x93, 'N', 'U', 'M', 'P', 'Y', 9, 0, 0, 0}), "version");
}

TEST(Npy, WrongDtypeForTypedRead) {
  std::string path = test::temp_dir("npy_dtype") + "/f.npy";
  std::vector<float> v = {1, 2};
  write_npy<float>(path, v, {2});
  try {
    read_npy_as<uint8_t>(path, nullptr);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), path + ": dtype is f4, expected u1");
  }
}

TEST(Npy, WriteRejectsShapeMismatch) {
  std::string path = test::temp_dir("npy_write") + "/f.npy";
  std::vector<float> v = {1, 2, 3};
  EXPECT_THROW(write_npy<float>(path, v, {2, 2}), std::runtime_error);
}

}  // namespace
}  // namespace vkt::io
