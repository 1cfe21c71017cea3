// SPDX-License-Identifier: Apache-2.0
// bag_io.h where no librosbag was found at configure time: bags are refused in one line.
#include <stdexcept>

#include "ros/bag/bag_io.h"

namespace vkt::ros {
namespace {

[[noreturn]] void no_ros(const std::string& path) {
  throw std::invalid_argument(path +
                              ": ROS bags need librosbag; this vkterrain was built without ROS 1 "
                              "(install it with `bash tools/setup.sh --ros`, then rebuild)");
}

}  // namespace

bool bag_support() { return false; }

std::vector<io::ScanJob> expand_bags(const std::vector<io::ScanJob>& jobs, const std::string&) {
  for (const auto& j : jobs)
    if (is_bag_path(j.path)) no_ros(j.path);
  return jobs;
}

io::Scan read_job_scan(const io::ScanJob& job) {
  if (job.message >= 0) no_ros(job.path);
  return io::read_scan(job.path);
}

std::vector<io::Pose> bag_poses(const std::vector<io::ScanJob>& jobs, const std::string&,
                                std::vector<int>&) {
  for (const auto& j : jobs)
    if (j.message >= 0) no_ros(j.path);
  throw std::runtime_error("--temporal reads poses from a bag's /tf: no bag given");
}

void write_bag(const std::string& path, const std::vector<io::Scan>&, const BagWriteOptions&) {
  no_ros(path);
}

}  // namespace vkt::ros
