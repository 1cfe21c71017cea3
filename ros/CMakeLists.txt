# SPDX-License-Identifier: Apache-2.0
# ros/: the ROS side of vkterrain (ros/README.md).
#   vkt_ros       ros/core: the PointCloud2 reader and the node's core, no ROS type (always built,
#                 tests/ros tests it; a ROS 2 wrapper would link it too)
#   vkt_ros_bag   ros/bag: bag input and output of the CLI, through librosbag where ROS 1 is
#                 found, else a stand-in that refuses bags in one line
#   vkterrain_node  ros/node: the ROS 1 node (only where ROS 1 is found)
# ROS 1 is Debian 12's (bash tools/setup.sh --ros): roscpp and tf2_ros through pkg-config;
# rosbag_storage by its library, since its .pc names a pluginlib.pc that Debian does not ship.
# VKT_ROS=AUTO (default) builds the ROS parts where the packages are, ON requires them, OFF skips.
set(VKT_ROS AUTO CACHE STRING "Build the ROS 1 node and bag input: AUTO, ON or OFF")

file(GLOB core CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp)
add_library(vkt_ros STATIC ${core})
target_link_libraries(vkt_ros PUBLIC vkt_mrf vkt_sensors vkt_temporal)

set(VKT_HAVE_ROS OFF CACHE INTERNAL "")
if(NOT VKT_ROS STREQUAL "OFF")
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(VKT_ROS1 QUIET IMPORTED_TARGET roscpp tf2_ros roslz4)
  endif()
  find_library(VKT_ROSBAG_STORAGE rosbag_storage)
  find_library(VKT_CONSOLE_BRIDGE console_bridge)
  find_library(VKT_BOOST_FILESYSTEM boost_filesystem)
  # rosbag/bag.h includes pluginlib, which in Debian 12 is the ROS 2 one: its headers and those
  # it includes (class_loader, rcpputils, rcutils, ament_index_cpp) sit one folder deeper, and
  # their CMake configs need ament's Python package. Found here by header instead.
  set(VKT_ROSBAG_INCLUDE_DIRS "")
  foreach(h pluginlib/class_loader.hpp class_loader/class_loader.hpp rcpputils/shared_library.hpp
            rcutils/types.h ament_index_cpp/get_package_prefix.hpp)
    string(REGEX REPLACE "/.*" "" sub ${h})
    find_path(VKT_INC_${sub} ${h} PATH_SUFFIXES ${sub})
    if(VKT_INC_${sub})
      list(APPEND VKT_ROSBAG_INCLUDE_DIRS ${VKT_INC_${sub}})
    else()
      set(VKT_ROSBAG_HEADERS_MISSING ON)
    endif()
  endforeach()
  find_library(VKT_CLASS_LOADER class_loader)
  find_path(VKT_ROS_MSGS_DIR sensor_msgs/PointCloud2.h)
  find_path(VKT_NAV_MSGS_DIR nav_msgs/OccupancyGrid.h)
  if(VKT_ROS1_FOUND AND VKT_ROSBAG_STORAGE AND VKT_CONSOLE_BRIDGE AND VKT_BOOST_FILESYSTEM
     AND VKT_ROS_MSGS_DIR AND VKT_NAV_MSGS_DIR AND NOT VKT_ROSBAG_HEADERS_MISSING
     AND VKT_CLASS_LOADER)
    set(VKT_HAVE_ROS ON CACHE INTERNAL "")
  elseif(VKT_ROS STREQUAL "ON")
    message(FATAL_ERROR "vkterrain: ROS 1 not found (bash tools/setup.sh --ros installs it)")
  else()
    message(STATUS "vkterrain: ROS 1 not found: no vkterrain_node, bags refused (bash tools/setup.sh --ros)")
  endif()
endif()

if(VKT_HAVE_ROS)
  # The files that include ROS 1's headers are C++17 (its generated messages use
  # std::allocator<void>::rebind, gone in C++20); they meet the C++20 rest through plain types.
  add_library(vkt_ros1_bag STATIC bag/bag_ros1.cpp)
  set_target_properties(vkt_ros1_bag PROPERTIES CXX_STANDARD 17)
  target_include_directories(vkt_ros1_bag PRIVATE ${CMAKE_SOURCE_DIR})
  target_include_directories(vkt_ros1_bag SYSTEM PRIVATE ${VKT_ROSBAG_INCLUDE_DIRS})
  target_link_libraries(vkt_ros1_bag PUBLIC PkgConfig::VKT_ROS1 ${VKT_ROSBAG_STORAGE}
                                            ${VKT_CONSOLE_BRIDGE} ${VKT_BOOST_FILESYSTEM}
                                            ${VKT_CLASS_LOADER})
  add_library(vkt_ros_bag STATIC bag/bag_io.cpp bag/bag_io_common.cpp)
  target_link_libraries(vkt_ros_bag PUBLIC vkt_ros vkt_ros1_bag)
  add_executable(vkterrain_node node/vkterrain_node.cpp)
  set_target_properties(vkterrain_node PROPERTIES CXX_STANDARD 17)
  target_include_directories(vkterrain_node PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(vkterrain_node PRIVATE vkt_ros PkgConfig::VKT_ROS1)
else()
  add_library(vkt_ros_bag STATIC bag/bag_io_none.cpp bag/bag_io_common.cpp)
  target_link_libraries(vkt_ros_bag PUBLIC vkt_ros)
endif()

# A ROS package folder in the build tree, so that `rosrun vkterrain vkterrain_node` and
# `roslaunch vkterrain vkterrain.launch` work with ROS_PACKAGE_PATH=<build>/ros (ros/README.md).
if(VKT_HAVE_ROS)
  set(pkg ${CMAKE_BINARY_DIR}/ros/vkterrain)
  configure_file(package.xml ${pkg}/package.xml COPYONLY)
  configure_file(launch/vkterrain.launch ${pkg}/launch/vkterrain.launch COPYONLY)
  add_custom_command(TARGET vkterrain_node POST_BUILD
                     COMMAND ${CMAKE_COMMAND} -E create_symlink $<TARGET_FILE:vkterrain_node>
                             ${pkg}/vkterrain_node)
endif()
