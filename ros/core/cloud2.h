// SPDX-License-Identifier: Apache-2.0
// A sensor_msgs/PointCloud2 read into an io::Scan without any ROS type, so that the ROS 1 node
// (ros/node), the bag input of the CLI (ros/bag) and a ROS 2 wrapper share one reader. ROS 1
// and ROS 2 lay the message out the same way (fields, point_step, row_step, data).
//
// Read: fields x, y, z (required), intensity (also "i" or "reflectance"; 0 when absent) and
// ring (a beam number: an integer 0..65535); any datatype of PointField (INT8 .. FLOAT64), any
// point step, any field order, either byte order; organised (height > 1) or not. Of a field
// with count > 1 the first element is taken. Points as io::read_scan keeps them: a no-return
// ((0, 0, 0) or a non-finite x, y or z, as drivers and PCL's organised clouds mark a shot with
// no echo) is dropped and counted; a finite point with a non-finite intensity is dropped and
// counted as invalid. An organised cloud without a ring field gets its row as the ring.
// A malformed cloud gives a CloudFault (the node logs each kind once and skips the cloud).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "host/io/point_cloud.h"
#include "ros/core/cloud2_types.h"

namespace vkt::ros {

size_t datatype_size(uint8_t datatype);  // 0 for an unknown datatype

// Reads `cloud` into `out` (its vectors are cleared and refilled: capacity is reused, so a warm
// caller allocates nothing). On a fault `out` is left empty and the error says why.
CloudError cloud2_to_scan(const Cloud2View& cloud, io::Scan& out);

// The labelled cloud's bytes (cloud2_types.h kLabelledPointStep) of points and their labels.
void labelled_cloud(std::span<const io::Point> points, std::span<const uint8_t> labels,
                    std::vector<uint8_t>& data);

}  // namespace vkt::ros
