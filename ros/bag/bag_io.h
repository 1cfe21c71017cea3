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
#include "host/io/sequence.h"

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

// The pose of every job for `classify BAG --temporal`: odom_frame -> the cloud's frame at the
// cloud's stamp, from the bag's /tf and /tf_static through tf2 (as the node gets it off the
// wire), sensor-to-odom; `drive` numbers the bags (each one a drive). Throws
// std::runtime_error: a job that is not a bag's cloud ("--temporal reads poses from the bag's
// /tf: <file> is not a bag message"), "<bag> message N: no pose odom -> velodyne at 1000000000.3
// (<tf2's words>)".
std::vector<io::Pose> bag_poses(const std::vector<io::ScanJob>& jobs, const std::string& odom_frame,
                                std::vector<int>& drive);

struct BagWriteOptions {
  std::string topic = "/velodyne_points";
  std::string frame = "velodyne";
  double rate_hz = 10;            // stamps 1 / rate apart ...
  double start_s = 1000000000.0;  // ... from this time (s since the epoch; 0 is not a ROS time)
  // One sensor-to-odom pose a scan (a sequence folder's, host/temporal/drive_poses.h), or none:
  // written as /tf, odom_frame -> frame, at each cloud's stamp, just before the cloud.
  std::vector<io::Pose> poses;
  std::string odom_frame = "odom";
};
// Writes the scans as PointCloud2 messages (x, y, z, intensity float32, 16 bytes a point; a
// `ring` uint16 at 16 where the scan has rings: point_step 18), unorganised, uncompressed, and
// the poses as /tf where given. Throws std::runtime_error naming the path.
void write_bag(const std::string& path, const std::vector<io::Scan>& scans,
               const BagWriteOptions& options);

}  // namespace vkt::ros
