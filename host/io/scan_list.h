// SPDX-License-Identifier: Apache-2.0
// The scans a list of paths names, as `vkterrain classify SCAN...`, Python's
// vkterrain.expand_scans() and the Dask runner (python/vkterrain/batch.py) read it:
//   a file: itself;
//   a directory: its .bin, .pcd and .npy files (any case), sorted by name;
//   a SemanticKITTI sequence folder (one holding velodyne/): velodyne/*.bin etc., sorted.
// Each scan's stem names its output folder (DIR/<stem>/), so two scans with one stem are refused.
#pragma once
#include <string>
#include <vector>

namespace vkt::io {

struct ScanJob {
  std::string path, stem;
  // A message of a ROS bag (ros/bag/bag_io.h: the CLI's bag input): the topic and the cloud's
  // index on it; message < 0 for a scan file.
  std::string topic;
  long message = -1;
};

// Throws std::invalid_argument naming the path: "<p>: no such file or directory", "<dir>: no
// .bin, .pcd or .npy scans in it", "<a> and <b> would both write <stem>/".
std::vector<ScanJob> expand_scans(const std::vector<std::string>& paths);

}  // namespace vkt::io
