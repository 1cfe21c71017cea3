// SPDX-License-Identifier: Apache-2.0
// ROS 1 bags as scan input and output of the CLI, through librosbag (Debian's librosbag-dev):
//   vkterrain classify BAG.bag --topic /velodyne_points --out DIR   every cloud, DIR/<NNNNNN>/
//   vkterrain convert SEQUENCE_DIR OUT.bag [--topic T --frame F --rate HZ]
// A bag's clouds become scan jobs named by their index on the topic (000000, 000001, ...) and
// are read with the node's own PointCloud2 reader (ros/core/cloud2.h), so the CLI labels a
// cloud from a bag exactly as vkterrain_node labels it off the wire.
// Built without ROS (no librosbag found at configure time), every call that needs a bag throws
// one line saying so and naming `bash tools/setup.sh --ros`.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "host/io/point_cloud.h"
#include "host/io/scan_list.h"

namespace vkt::ros {

bool bag_support();                         // built with librosbag
bool is_bag_path(const std::string& path);  // a .bag file name (any case)

// Replaces every .bag job by one job per sensor_msgs/PointCloud2 message of `topic` in it (bag
// order, i.e. receive time). Throws std::invalid_argument naming the bag: no --topic, a topic
// the bag lacks (the PointCloud2 topics it has are listed), a bag that cannot be opened, two
// inputs writing one stem.
std::vector<io::ScanJob> expand_bags(const std::vector<io::ScanJob>& jobs,
                                     const std::string& topic);

// The scan of a job: a bag message (cloud2_to_scan; a malformed cloud throws
// std::runtime_error "<bag> message N: <why>") or a file (io::read_scan).
io::Scan read_job_scan(const io::ScanJob& job);

struct BagWriteOptions {
  std::string topic = "/velodyne_points";
  std::string frame = "velodyne";
  double rate_hz = 10;            // stamps 1 / rate apart ...
  double start_s = 1000000000.0;  // ... from this time (s since the epoch; 0 is not a ROS time)
};
// Writes the scans as PointCloud2 messages (x, y, z, intensity float32, 16 bytes a point; a
// `ring` uint16 at 16 where the scan has rings: point_step 18), unorganised, uncompressed.
// Throws std::runtime_error naming the path.
void write_bag(const std::string& path, const std::vector<io::Scan>& scans,
               const BagWriteOptions& options);

}  // namespace vkt::ros
