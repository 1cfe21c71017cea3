// SPDX-License-Identifier: Apache-2.0
// librosbag behind plain C++17 types (cloud2_types.h says why): bag_ros1.cpp is the one file
// that includes rosbag's headers; bag_io.cpp (C++20) builds the CLI's bag input on it.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ros/core/cloud2_types.h"
#include "ros/core/transform.h"

namespace vkt::ros {

// One PointCloud2 message with its own storage.
struct BagCloud {
  std::string frame;
  double stamp_s = 0;
  uint32_t stamp_sec = 0, stamp_nsec = 0;  // as read, exactly (a double is 0.1 us coarse here)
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
  // Message k's header alone (frame, stamps, seq; the rest of `out` left as it was): its points
  // are not deserialised.
  void read_header(size_t k, BagCloud& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The topics of the bag that carry sensor_msgs/PointCloud2, sorted.
std::vector<std::string> bag_cloud_topics(const std::string& path);

// Every /tf and /tf_static message of a bag in one tf2::BufferCore (tf2's own lookup, as the
// node's tf2_ros::Buffer does it off the wire: chains of frames, interpolation between stamps;
// its cache holds the whole bag).
class BagTransforms {
 public:
  explicit BagTransforms(const std::string& path);  // throws std::runtime_error
  ~BagTransforms();
  size_t messages() const;  // /tf and /tf_static messages read
  // The transform that takes points of `source` into `target` at the stamp (sec, nsec); false
  // and `why` (tf2's words) where the bag cannot give it.
  bool lookup(const std::string& target, const std::string& source, uint32_t sec, uint32_t nsec,
              RigidTransform& out, std::string& why) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class BagCloudWriter {
 public:
  explicit BagCloudWriter(const std::string& path);  // throws std::runtime_error
  ~BagCloudWriter();
  void write(const std::string& topic, const BagCloud& cloud);  // stamped with cloud.stamp_s
  // One tf2_msgs/TFMessage on /tf: parent -> child (points of child into parent) at stamp_s.
  void write_tf(const std::string& parent, const std::string& child, double stamp_s,
                const RigidTransform& t);
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkt::ros
