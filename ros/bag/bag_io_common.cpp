// SPDX-License-Identifier: Apache-2.0
// The parts of bag_io.h that need no ROS (built with and without it).
#include <cctype>
#include <filesystem>

#include "ros/bag/bag_io.h"

namespace vkt::ros {

bool is_bag_path(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".bag";
}

}  // namespace vkt::ros
