// SPDX-License-Identifier: Apache-2.0
// Per-point SemanticKITTI labels: the learning map, .label and learning-id .npy files, and every
// malformed file (one clear error naming the file).
#include "host/io/point_labels.h"

#include <gtest/gtest.h>

#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

std::vector<uint8_t> label_bytes(const std::vector<uint32_t>& words) {
  std::vector<uint8_t> b;
  for (uint32_t w : words)
    for (int k = 0; k < 4; ++k) b.push_back(uint8_t(w >> (8 * k)));
  return b;
}

TEST(PointLabels, LearningMapAsPublished) {
  EXPECT_EQ(learning_id_from_raw(40), 9);   // road
  EXPECT_EQ(learning_id_from_raw(60), 9);   // lane-marking -> road
  EXPECT_EQ(learning_id_from_raw(44), 10);  // parking
  EXPECT_EQ(learning_id_from_raw(48), 11);  // sidewalk
  EXPECT_EQ(learning_id_from_raw(49), 12);  // other-ground
  EXPECT_EQ(learning_id_from_raw(72), 17);  // terrain
  EXPECT_EQ(learning_id_from_raw(70), 15);  // vegetation
  EXPECT_EQ(learning_id_from_raw(50), 13);  // building
  EXPECT_EQ(learning_id_from_raw(10), 1);   // car
  EXPECT_EQ(learning_id_from_raw(252), 1);  // moving-car -> car
  EXPECT_EQ(learning_id_from_raw(254), 6);  // moving-person -> person
  EXPECT_EQ(learning_id_from_raw(13), 5);   // bus -> other-vehicle
  EXPECT_EQ(learning_id_from_raw(52), 0);   // other-structure -> unlabeled
  EXPECT_EQ(learning_id_from_raw(1), 0);    // outlier -> unlabeled
  EXPECT_EQ(learning_id_from_raw(81), 19);  // traffic-sign
  EXPECT_EQ(learning_id_from_raw(41), -1);  // not in the map
  EXPECT_EQ(learning_id_from_raw(260), -1);
  EXPECT_STREQ(learning_class_name(17), "terrain");
  EXPECT_STREQ(learning_class_name(20), "?");
}

TEST(PointLabels, ReadsLabelFilesThroughTheMapIgnoringInstances) {
  std::string dir = test::temp_dir("labels_read");
  // instance ids in the high 16 bits must not matter
  write_file_bytes(dir + "/a.label", label_bytes({40, 72 | (5u << 16), 252 | (9u << 16), 0, 81}));
  EXPECT_EQ(read_point_labels(dir + "/a.label", 5), (std::vector<uint8_t>{9, 17, 1, 0, 19}));
  EXPECT_EQ(read_point_labels(dir + "/a.label", kAnyCount).size(), 5u);
}

TEST(PointLabels, ReadsLearningIdNpyInt32AndUint8) {
  std::string dir = test::temp_dir("labels_npy");
  std::vector<int32_t> ids = {0, 9, 19, 12, 17, 1};
  write_npy<int32_t>(dir + "/l.npy", ids, {6});
  EXPECT_EQ(read_point_labels(dir + "/l.npy", 6), (std::vector<uint8_t>{0, 9, 19, 12, 17, 1}));
  std::vector<uint8_t> b = {9, 15};
  write_npy<uint8_t>(dir + "/b.npy", b, {2, 1});
  EXPECT_EQ(read_point_labels(dir + "/b.npy", 2), (std::vector<uint8_t>{9, 15}));
}

void expect_error(const std::string& path, size_t n, const std::string& what) {
  try {
    read_point_labels(path, n);
    ADD_FAILURE() << path << " was accepted";
  } catch (const std::runtime_error& e) {
    std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
    EXPECT_NE(m.find(what), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(PointLabels, EveryBadFileIsOneClearError) {
  std::string dir = test::temp_dir("labels_bad");
  write_file_bytes(dir + "/ok.label", label_bytes({40, 40, 40}));
  expect_error(dir + "/ok.label", 4, "3 labels for a scan of 4 points");
  auto trunc = label_bytes({40, 40, 40});
  trunc.pop_back();
  write_file_bytes(dir + "/trunc.label", trunc);
  expect_error(dir + "/trunc.label", 3, "not a multiple of 4");
  write_file_bytes(dir + "/unknown.label", label_bytes({40, 41}));
  expect_error(dir + "/unknown.label", 2, "semantic id 41");
  expect_error(dir + "/missing.label", 2, "cannot open");
  write_file_bytes(dir + "/x.txt", label_bytes({40}));
  expect_error(dir + "/x.txt", 1, "unknown label format");
  std::vector<int32_t> big = {9, 20};
  write_npy<int32_t>(dir + "/big.npy", big, {2});
  expect_error(dir + "/big.npy", 2, "learning id 20");
  std::vector<int32_t> neg = {-1};
  write_npy<int32_t>(dir + "/neg.npy", neg, {1});
  expect_error(dir + "/neg.npy", 1, "learning id -1");
  std::vector<float> f = {9.0f};
  write_npy<float>(dir + "/f.npy", f, {1});
  expect_error(dir + "/f.npy", 1, "dtype f4");
  std::vector<int32_t> two = {9, 9, 9, 9};
  write_npy<int32_t>(dir + "/two.npy", two, {2, 2});
  expect_error(dir + "/two.npy", 4, "shape (2, 2)");
  write_npy<int32_t>(dir + "/count.npy", two, {4});
  expect_error(dir + "/count.npy", 5, "4 labels for a scan of 5 points");
  const std::vector<uint8_t> stub = {0x93, 'N', 'U'};
  write_file_bytes(dir + "/trunc.npy", stub);
  expect_error(dir + "/trunc.npy", 1, "trunc.npy");
}

}  // namespace
}  // namespace vkt::io
