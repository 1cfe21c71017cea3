// SPDX-License-Identifier: Apache-2.0
// librosbag behind plain C++17 types (cloud2_types.h says why): bag_ros1.cpp is the one file
// that includes rosbag's headers; bag_io.cpp (C++20) builds the CLI's bag input on it.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ros/core/cloud2_types.h"

namespace vkt::ros {

// One PointCloud2 message with its own storage.
struct BagCloud {
  std::string frame;
  double stamp_s = 0;
  uint32_t seq = 0;
  uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
  bool is_bigendian = false;
  std::vector<Cloud2Field> fields;
  std::vector<uint8_t> data;
  Cloud2View view() const;
};

// The sensor_msgs/PointCloud2 messages of one topic, in bag order. Errors throw
// std::runtime_error with librosbag's words (the caller names the bag).
class BagCloudReader {
 public:
  BagCloudReader(const std::string& path, const std::string& topic);
  ~BagCloudReader();
  size_t size() const;
  // The datatype of message k's connection ("sensor_msgs/PointCloud2" for a cloud).
  std::string datatype(size_t k) const;
  void read(size_t k, BagCloud& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The topics of the bag that carry sensor_msgs/PointCloud2, sorted.
std::vector<std::string> bag_cloud_topics(const std::string& path);

class BagCloudWriter {
 public:
  explicit BagCloudWriter(const std::string& path);  // throws std::runtime_error
  ~BagCloudWriter();
  void write(const std::string& topic, const BagCloud& cloud);  // stamped with cloud.stamp_s
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkt::ros
