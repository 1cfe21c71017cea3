// SPDX-License-Identifier: Apache-2.0
// A rigid transform as tf2 carries it (geometry_msgs/Transform: a translation and a unit
// quaternion x, y, z, w), and vkterrain's row-major 3 x 4 pose (host/io/sequence.h), as plain
// C++17 types (cloud2_types.h says why). The node (a pose from tf2_ros), `classify BAG
// --temporal` (the bag's /tf through tf2's BufferCore) and `convert` (a sequence folder's poses
// written as /tf) all go through these two functions, so that a pose read off the wire is the
// pose the CLI reads from the same bag, bit for bit.
#pragma once

namespace vkt::ros {

struct RigidTransform {
  double translation[3] = {0, 0, 0};
  double rotation[4] = {0, 0, 0, 1};  // quaternion x, y, z, w
};

// The pose [R | t] of the transform, row-major 3 x 4 (m[4 * i + j] = R(i, j), m[4 * i + 3] =
// t(i)); the quaternion is normalised first (a message's need not be to the last bit). A zero or
// non-finite quaternion gives a matrix of NaNs (the caller's rigidity check refuses it).
void pose_of(const RigidTransform& t, double m[12]);

// The transform of a row-major 3 x 4 pose whose left 3 x 3 is a rotation (Shepperd's method:
// the largest of w, x, y, z first, so that no division is by a small number); w >= 0.
RigidTransform transform_of(const double m[12]);

}  // namespace vkt::ros
