// SPDX-License-Identifier: Apache-2.0
// A sensor_msgs/PointCloud2 as plain types, C++17 on purpose: ROS 1's generated message headers
// do not compile as C++20 (they use std::allocator<void>::rebind, removed in C++20), so the
// files that include them (ros/node, ros/bag/bag_ros1.cpp) are built as C++17 and meet the rest
// of vkterrain only through this header, node_core.h and bag_ros1.h.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>

namespace vkt::ros {

// sensor_msgs/PointField's datatype constants.
enum : uint8_t { kInt8 = 1, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

struct Cloud2Field {
  std::string name;
  uint32_t offset = 0;
  uint8_t datatype = 0;
  uint32_t count = 1;
};

// The message's layout and bytes (borrowed: valid while the message is).
struct Cloud2View {
  uint32_t height = 0, width = 0, point_step = 0, row_step = 0;
  bool is_bigendian = false;
  const Cloud2Field* fields = nullptr;
  size_t field_count = 0;
  const uint8_t* data = nullptr;
  size_t size = 0;  // bytes of data
};

// What is wrong with a cloud; kinds are logged once each, the text says this cloud's numbers.
enum class CloudFault {
  None,
  MissingField,  // no x, y or z field
  BadField,      // an unknown datatype, count 0, or a ring that is not an integer type
  StepTooSmall,  // a field reaches past point_step
  SizeMismatch,  // width x height x point_step, row_step and the data's length disagree
  BadRing,       // a ring value outside 0..65535
  NoReturns,     // no point with a return (an empty cloud included)
};
const char* fault_name(CloudFault f);

struct CloudError {
  CloudFault fault = CloudFault::None;
  std::string text;  // "point_step 12 is smaller than the fields (intensity at 12 needs 16)"
  explicit operator bool() const { return fault != CloudFault::None; }
};

// The labelled cloud the node publishes (~points): one 20-byte point per classified point,
// float32 x, y, z, intensity at 0, 4, 8, 12 and uint8 label at 16 (host/mrf/point_labels.h's
// values; 3 bytes of padding), little-endian, unorganised.
constexpr uint32_t kLabelledPointStep = 20;
constexpr size_t kLabelledFieldCount = 5;
const Cloud2Field* labelled_fields();  // kLabelledFieldCount fields

}  // namespace vkt::ros
