// SPDX-License-Identifier: Apache-2.0
// bag_io.h on librosbag (through bag_ros1.h; built where ROS 1 is found: ros/CMakeLists.txt).
#include "ros/bag/bag_io.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>

#include "ros/bag/bag_ros1.h"
#include "ros/core/cloud2.h"
#include "ros/core/transform.h"

namespace vkt::ros {
namespace {

constexpr const char* kCloudType = "sensor_msgs/PointCloud2";

// The bag last read, kept open: classify reads its messages one after another, and opening a
// bag reads its whole index. Never destroyed at exit, on purpose: a rosbag::Bag closed during
// static destruction, after librosbag's plugin loader is gone, corrupted the heap (an abort at
// exit); the process's end closes the file.
BagCloudReader& open_bag(const std::string& path, const std::string& topic) {
  static auto *open_path = new std::string, *open_topic = new std::string;
  static BagCloudReader* open = nullptr;
  if (open && *open_path == path && *open_topic == topic) return *open;
  delete open;
  open = nullptr;
  try {
    open = new BagCloudReader(path, topic);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  *open_path = path;
  *open_topic = topic;
  return *open;
}

std::string cloud_topics(const std::string& path) {
  std::string list;
  for (const auto& t : bag_cloud_topics(path)) list += (list.empty() ? "" : ", ") + t;
  return list.empty() ? "none" : list;
}

std::string stem_of(size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06zu", k);
  return buf;
}

}  // namespace

bool bag_support() { return true; }

std::vector<io::ScanJob> expand_bags(const std::vector<io::ScanJob>& jobs,
                                     const std::string& topic) {
  std::vector<io::ScanJob> out;
  std::map<std::string, std::string> seen;  // stem -> source
  for (const auto& j : jobs) {
    if (!is_bag_path(j.path)) {
      seen.emplace(j.stem, j.path);
      out.push_back(j);
      continue;
    }
    if (topic.empty())
      throw std::invalid_argument(
          j.path + ": a bag needs --topic (its PointCloud2 topics: " + cloud_topics(j.path) + ")");
    BagCloudReader& b = open_bag(j.path, topic);
    if (b.size() == 0)
      throw std::invalid_argument(j.path + ": no messages on topic " + topic +
                                  " (its PointCloud2 topics: " + cloud_topics(j.path) + ")");
    for (size_t k = 0; k < b.size(); ++k) {
      if (b.datatype(k) != kCloudType)
        throw std::invalid_argument(j.path + ": topic " + topic + " holds " + b.datatype(k) +
                                    ", not " + kCloudType);
      io::ScanJob job{j.path, stem_of(k), topic, long(k)};
      auto [it, fresh] = seen.emplace(job.stem, j.path);
      if (!fresh)
        throw std::invalid_argument(j.path + " message " + job.stem + " and " + it->second +
                                    " would both write " + job.stem + "/");
      out.push_back(job);
    }
  }
  return out;
}

io::Scan read_job_scan(const io::ScanJob& job) {
  if (job.message < 0) return io::read_scan(job.path);
  const std::string where = job.path + " message " + std::to_string(job.message);
  BagCloudReader& b = open_bag(job.path, job.topic);
  if (size_t(job.message) >= b.size()) throw std::runtime_error(where + ": no such message");
  BagCloud cloud;
  try {
    b.read(size_t(job.message), cloud);
  } catch (const std::exception& e) {  // a truncated or corrupt record
    throw std::runtime_error(where + ": " + e.what());
  }
  io::Scan scan;
  if (CloudError e = cloud2_to_scan(cloud.view(), scan))
    throw std::runtime_error(where + ": " + e.text);
  return scan;
}

std::vector<io::Pose> bag_poses(const std::vector<io::ScanJob>& jobs, const std::string& odom_frame,
                                std::vector<int>& drive) {
  std::vector<io::Pose> poses;
  drive.clear();
  std::unique_ptr<BagTransforms> tf;
  std::string tf_path;
  BagCloud cloud;
  for (const io::ScanJob& job : jobs) {
    if (job.message < 0)
      throw std::runtime_error("--temporal reads a bag's poses from its /tf: " + job.path +
                               " is not a bag's cloud (classify bags and files apart)");
    const std::string where = job.path + " message " + std::to_string(job.message);
    if (!tf || tf_path != job.path) {
      try {
        tf = std::make_unique<BagTransforms>(job.path);
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(job.path + ": " + e.what());
      }
      tf_path = job.path;
      drive.push_back(drive.empty() ? 0 : drive.back() + 1);
    } else {
      drive.push_back(drive.back());
    }
    try {
      open_bag(job.path, job.topic).read_header(size_t(job.message), cloud);  // not its points
    } catch (const std::exception& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
    RigidTransform t;
    std::string why;
    if (!tf->lookup(odom_frame, cloud.frame, cloud.stamp_sec, cloud.stamp_nsec, t, why)) {
      char stamp[32];
      std::snprintf(stamp, sizeof stamp, "%.6f", cloud.stamp_s);
      throw std::runtime_error(where + ": no pose " + odom_frame + " -> " + cloud.frame + " at " +
                               stamp + " (" + std::to_string(tf->messages()) +
                               " /tf messages in the bag; tf2: " + why + ")");
    }
    io::Pose p;
    pose_of(t, p.m.data());
    if (const std::string bad = io::rigid_error(p); !bad.empty())
      throw std::runtime_error(where + ": its pose " + bad);
    poses.push_back(p);
  }
  return poses;
}

void write_bag(const std::string& path, const std::vector<io::Scan>& scans,
               const BagWriteOptions& o) {
  if (!(o.rate_hz > 0) || !std::isfinite(o.rate_hz))
    throw std::invalid_argument("--rate: must be > 0");
  if (!o.poses.empty() && o.poses.size() != scans.size())
    throw std::invalid_argument(path + ": " + std::to_string(o.poses.size()) + " poses for " +
                                std::to_string(scans.size()) + " scans");
  try {
    BagCloudWriter bag(path);
    BagCloud c;
    c.frame = o.frame;
    for (size_t k = 0; k < scans.size(); ++k) {
      const io::Scan& s = scans[k];
      const bool rings = !s.points.empty() && s.ring.size() == s.points.size();
      c.fields = {{"x", 0, kFloat32, 1},
                  {"y", 4, kFloat32, 1},
                  {"z", 8, kFloat32, 1},
                  {"intensity", 12, kFloat32, 1}};
      if (rings) c.fields.push_back({"ring", 16, kUInt16, 1});
      c.height = 1;
      c.width = uint32_t(s.points.size());
      c.point_step = rings ? 18 : 16;
      c.row_step = c.point_step * c.width;
      c.data.resize(size_t(c.row_step));
      for (size_t p = 0; p < s.points.size(); ++p) {
        uint8_t* d = c.data.data() + p * c.point_step;
        std::memcpy(d, &s.points[p], 16);
        if (rings) std::memcpy(d + 16, &s.ring[p], 2);
      }
      c.seq = uint32_t(k);
      c.stamp_s = o.start_s + double(k) / o.rate_hz;
      if (!o.poses.empty())  // first, so that a player sends the pose before its cloud
        bag.write_tf(o.odom_frame, o.frame, c.stamp_s, transform_of(o.poses[k].m.data()));
      bag.write(o.topic, c);
    }
    bag.close();
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

}  // namespace vkt::ros
