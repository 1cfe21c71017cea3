// SPDX-License-Identifier: Apache-2.0
// sensor_msgs/PointCloud2 (ROS 1) to and from the plain types of ros/core/cloud2_types.h: the
// one place that knows the message type, shared by the node and the bag input. C++17.
#pragma once
#include <sensor_msgs/PointCloud2.h>

#include <vector>

#include "ros/core/cloud2_types.h"

namespace vkt::ros {

// msg's fields into `fields` (reused: no allocation once its strings have grown).
inline void fields_of(const sensor_msgs::PointCloud2& msg, std::vector<Cloud2Field>& fields) {
  fields.resize(msg.fields.size());
  for (size_t k = 0; k < msg.fields.size(); ++k) {
    fields[k].name.assign(msg.fields[k].name);
    fields[k].offset = msg.fields[k].offset;
    fields[k].datatype = msg.fields[k].datatype;
    fields[k].count = msg.fields[k].count;
  }
}

// The view borrows msg's data and `fields` (the caller's storage).
inline Cloud2View view_of(const sensor_msgs::PointCloud2& msg, std::vector<Cloud2Field>& fields) {
  fields_of(msg, fields);
  Cloud2View v;
  v.height = msg.height;
  v.width = msg.width;
  v.point_step = msg.point_step;
  v.row_step = msg.row_step;
  v.is_bigendian = msg.is_bigendian != 0;
  v.fields = fields.data();
  v.field_count = fields.size();
  v.data = msg.data.data();
  v.size = msg.data.size();
  return v;
}

inline void set_fields(sensor_msgs::PointCloud2& msg, const Cloud2Field* fields, size_t n) {
  msg.fields.resize(n);
  for (size_t k = 0; k < n; ++k) {
    msg.fields[k].name = fields[k].name;
    msg.fields[k].offset = fields[k].offset;
    msg.fields[k].datatype = fields[k].datatype;
    msg.fields[k].count = fields[k].count;
  }
}

}  // namespace vkt::ros
