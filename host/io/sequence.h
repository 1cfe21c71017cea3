// SPDX-License-Identifier: Apache-2.0
// Poses of a drive: the sensor-to-world pose of every scan (host/temporal fuses scans with them).
//
// Two formats, each with its frame convention:
//   a SemanticKITTI / KITTI-odometry sequence folder: poses.txt holds one row-major 3 x 4 pose
//     a line, line k = frame k, of the LEFT CAMERA (camera 0) in the first camera frame;
//     calib.txt's `Tr:` line is the velodyne -> camera-0 transform. The sensor-to-world pose
//     of frame k is then inv(Tr) * P_k * Tr (world = frame 0's velodyne frame, up to P_0).
//     A scan's frame number is its file stem (velodyne/000005.bin is line 5).
//   a pose file (--poses FILE): one row-major 3 x 4 SENSOR-to-world pose a line, line k for
//     the k-th scan in order; the line count must equal the scan count.
// Every pose must be rigid: a rotation (R^T R = I and det R = 1 within 1e-4) and a finite
// translation. Faults throw std::runtime_error("<file>: <what>") naming the file and line.
#pragma once
#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "host/io/point_cloud.h"

namespace vkt::io {

// Row-major 3 x 4 [R | t]: x_world = R x_sensor + t.
struct Pose {
  std::array<double, 12> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  double r(int i, int j) const { return m[size_t(4 * i + j)]; }
  double t(int i) const { return m[size_t(4 * i + 3)]; }
};

Pose compose(const Pose& a, const Pose& b);  // a * b
Pose inverse(const Pose& a);                 // of a rigid pose: [R^T | -R^T t]
// "" when p is rigid, else why not ("not a rotation: R^T R differs from I by 0.3").
std::string rigid_error(const Pose& p);
Point apply(const Pose& p, const Point& q);  // intensity kept

// One pose a line (12 numbers, whitespace separated; blank lines end nothing and are refused),
// each checked rigid. Throws "<name>: line N: ...".
std::vector<Pose> parse_poses(std::string_view text, const std::string& name);
// calib.txt's `Tr:` line (12 numbers) as a pose. Throws "<name>: no Tr: line (velodyne to
// camera)" and the like.
Pose parse_calib_tr(std::string_view text, const std::string& name);

// Reads a --poses FILE (sensor-to-world already).
std::vector<Pose> read_pose_file(const std::string& path);
// Whether dir is a sequence folder with poses: it holds poses.txt (calib.txt is then required).
bool has_sequence_poses(const std::string& dir);
// The sensor-to-world poses of a sequence folder, line k = frame k: inv(Tr) * P_k * Tr.
std::vector<Pose> read_sequence_poses(const std::string& dir);

// The frame number of a scan in a sequence folder: its stem as a decimal number ("000005" -> 5);
// throws std::runtime_error naming the path when the stem is not one.
size_t frame_number(const std::string& path);

}  // namespace vkt::io
