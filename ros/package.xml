<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- So that rosrun and roslaunch find vkterrain_node: CMake puts this file, the launch file and
     a link to bin/vkterrain_node in build/ros/vkterrain/ (ros/README.md). -->
<package format="2">
  <name>vkterrain</name>
  <version>0.1.0</version>
  <description>Terrain classification (road, rough, obstacle) of lidar clouds on the GPU through Vulkan</description>
  <maintainer email="vkterrain@example.invalid">vkterrain</maintainer>
  <license>Apache-2.0</license>
  <depend>roscpp</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
</package>
