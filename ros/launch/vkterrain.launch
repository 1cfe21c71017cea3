<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- vkterrain_node on a lidar's clouds (ros/README.md):
       roslaunch vkterrain vkterrain.launch cloud:=/velodyne_points backend:=cpu
     with temporal:=true the poses come from tf2 (odom_frame -> the cloud's frame). -->
<launch>
  <arg name="cloud" default="/velodyne_points"/>
  <arg name="backend" default="auto"/>
  <arg name="model" default="real"/>
  <arg name="grid_size" default="100"/>
  <arg name="cell" default="0.5"/>
  <arg name="sensor" default="auto"/>
  <arg name="point_labels" default="true"/>
  <arg name="layers" default="false"/>
  <arg name="temporal" default="false"/>
  <arg name="odom_frame" default="odom"/>
  <arg name="tf_wait" default="0.1"/>
  <node name="vkterrain" pkg="vkterrain" type="vkterrain_node" output="screen" required="true">
    <remap from="cloud" to="$(arg cloud)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="model" value="$(arg model)"/>
    <param name="grid_size" value="$(arg grid_size)"/>
    <param name="cell" value="$(arg cell)"/>
    <param name="sensor" value="$(arg sensor)"/>
    <param name="point_labels" value="$(arg point_labels)"/>
    <param name="layers" value="$(arg layers)"/>
    <param name="temporal" value="$(arg temporal)"/>
    <param name="odom_frame" value="$(arg odom_frame)"/>
    <param name="tf_wait" value="$(arg tf_wait)"/>
  </node>
</launch>
