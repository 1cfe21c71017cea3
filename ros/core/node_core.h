// SPDX-License-Identifier: Apache-2.0
// What vkterrain_node does per cloud, without ROS: the ROS 1 node (ros/node/vkterrain_node.cpp)
// is a thin wrapper over it, and a ROS 2 node would be a second one (ros/README.md). C++17, as
// cloud2_types.h explains (the classifier behind it is C++20: an opaque Impl).
//
//   NodeCore core(parameters);                  // one classifier for the node's life
//   if (const NodeOutput* o = core.process(view, &error)) publish(o->occupancy, o->points);
//   else if (core.first_of_kind(error)) log(error.text);   // malformed: logged once per kind
//
// Outputs, all storage owned and reused by the core (valid until the next process()):
//   occupancy  nav_msgs/OccupancyGrid's data: road 0, rough 50, obstacle 100, unknown -1;
//              width = height = cells per side, row-major from the grid's lower-left corner
//              (x = -half, y = -half: origin_m) with x along a row, in the cloud's frame;
//   points     the labelled cloud (cloud2_types.h: x, y, z, intensity, label) of the cloud's
//              valid points, in order, when the point_labels parameter is on (default).
// Where it allocates: the classifier's CPU path per scan (host/mrf/terrain_classifier.h); the
// Vulkan path and everything here allocate nothing once the largest cloud has passed (no C++
// allocation: tests/ros node_alloc_test.cpp; the sensor is told again every 64th cloud, which
// allocates then), the layers parameter per cloud.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ros/core/cloud2_types.h"

namespace vkt::ros {

struct NodeSettings;  // node_settings.h

// Parameters as (name, text) pairs: every classify option by its table name
// (host/mrf/classify_options.h: model, grid_size, cell, alpha, sweeps, seed, ...) and backend
// (auto | vulkan | cpu), device, point_labels, layers, sensor.
using Parameters = std::vector<std::pair<std::string, std::string>>;
std::vector<std::string> parameter_names();

struct NodeOutput {
  const int8_t* occupancy = nullptr;  // cells x cells
  int cells = 0;                      // per side
  float cell_m = 0;                   // resolution
  float origin_m[2] = {0, 0};         // the grid's lower-left corner in the cloud's frame
  const uint8_t* points = nullptr;    // kLabelledPointStep bytes a point
  size_t point_count = 0;
  double classify_ms = 0;
  size_t cells_per_class[4] = {0, 0, 0, 0};
  // With the layers parameter: the cell layers of `vkterrain classify --layers`
  // (host/mrf/outputs.h), cells x cells each in labels.npy's orientation (row 0 ahead, col 0
  // left); nullptr without it.
  const float* ground_height = nullptr;  // m, NaN without a ground reference
  const float* max_height = nullptr;     // m, NaN in an empty cell
  const int32_t* cell_points = nullptr;  // returns in the cell (point_count.npy)
};

class NodeCore {
 public:
  // Throws std::invalid_argument("<name>: <why>") for a bad or unknown parameter, a Vulkan
  // error where Vulkan was asked for and fails, std::runtime_error for an unreadable model.
  explicit NodeCore(const Parameters& parameters);
  explicit NodeCore(const NodeSettings& settings);
  ~NodeCore();
  NodeCore(const NodeCore&) = delete;
  NodeCore& operator=(const NodeCore&) = delete;

  // Classifies one cloud; nullptr and `error` set for a malformed cloud (nothing to publish).
  const NodeOutput* process(const Cloud2View& cloud, CloudError* error);
  // True the first time a fault of this kind is seen (the node logs it then, once).
  bool first_of_kind(const CloudError& e);
  std::string backend() const;  // "cpu" or "vulkan" (auto settles on the first cloud)
  std::string device() const;
  std::string sensor() const;  // given, or detected on the first cloud ("unknown": no match)
  bool point_labels() const;
  bool layers() const;
  size_t skipped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkt::ros
