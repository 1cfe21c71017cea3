// SPDX-License-Identifier: Apache-2.0
// geometry_msgs/Transform (ROS 1, what tf2 looks up) to ros/core/transform.h's RigidTransform:
// shared by the node and the bag input. C++17.
#pragma once
#include <geometry_msgs/Transform.h>

#include "ros/core/transform.h"

namespace vkt::ros {

inline void rigid_transform_of(const geometry_msgs::Transform& t, RigidTransform& out) {
  out.translation[0] = t.translation.x;
  out.translation[1] = t.translation.y;
  out.translation[2] = t.translation.z;
  out.rotation[0] = t.rotation.x;
  out.rotation[1] = t.rotation.y;
  out.rotation[2] = t.rotation.z;
  out.rotation[3] = t.rotation.w;
}

}  // namespace vkt::ros
