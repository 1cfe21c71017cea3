// SPDX-License-Identifier: Apache-2.0
#include "host/temporal/drive_poses.h"

#include <filesystem>
#include <map>
#include <stdexcept>

namespace vkt::temporal {
namespace fs = std::filesystem;

DrivePoses drive_poses(const std::vector<io::ScanJob>& jobs, const std::string& pose_file) {
  DrivePoses d;
  if (!pose_file.empty()) {
    d.pose = io::read_pose_file(pose_file);
    if (d.pose.size() != jobs.size())
      throw std::runtime_error(pose_file + ": " + std::to_string(d.pose.size()) + " poses for " +
                               std::to_string(jobs.size()) + " scans (one a line, in order)");
    d.drive.assign(jobs.size(), 0);
    return d;
  }
  std::map<std::string, std::vector<io::Pose>> read;  // sequence folder -> its poses
  std::string last;
  int drive = -1;
  for (const io::ScanJob& job : jobs) {
    const fs::path scan(job.path);
    const fs::path seq = scan.parent_path().filename() == "velodyne"
                             ? scan.parent_path().parent_path()
                             : scan.parent_path();
    if (!io::has_sequence_poses(seq.string()))
      throw std::runtime_error(job.path +
                               ": no poses for it (a sequence folder's poses.txt and calib.txt, "
                               "or --poses FILE)");
    auto it = read.find(seq.string());
    if (it == read.end())
      it = read.emplace(seq.string(), io::read_sequence_poses(seq.string())).first;
    const size_t k = io::frame_number(job.path);
    if (k >= it->second.size())
      throw std::runtime_error((seq / "poses.txt").string() + ": no line for frame " +
                               std::to_string(k) + " (it has " + std::to_string(it->second.size()) +
                               ")");
    if (seq.string() != last) ++drive, last = seq.string();
    d.pose.push_back(it->second[k]);
    d.drive.push_back(drive);
  }
  return d;
}

}  // namespace vkt::temporal
