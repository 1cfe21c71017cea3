// SPDX-License-Identifier: Apache-2.0
// What vkterrain_node does per cloud, without ROS: the ROS 1 node (ros/node/vkterrain_node.cpp)
// is a thin wrapper over it, and a ROS 2 node would be a second one (ros/README.md). C++17, as
// cloud2_types.h explains (the classifier behind it is C++20: an opaque Impl).
//
//   NodeCore core(parameters);                  // one classifier for the node's life
//   if (const NodeOutput* o = core.process(view, &error, pose)) publish(o->occupancy, o->points);
//   else if (core.first_of_kind(error)) log(error.text);   // malformed: logged once per kind
//
// With the temporal parameter each cloud is fused with the earlier ones (host/temporal, as
// `vkterrain classify SEQ --temporal` does) through `pose`, the cloud's frame -> odom at the
// cloud's stamp; a cloud without a pose (nullptr: tf2 had none in time) is classified alone and
// leaves the store as it was (the node logs that once).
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
// allocates then). The layers parameter's buffers are reused too.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ros/core/cloud2_types.h"
#include "ros/core/transform.h"

namespace vkt::ros {

struct NodeSettings;  // node_settings.h

// Parameters as (name, text) pairs: every classify option by its table name
// (host/mrf/classify_options.h: model, grid_size, cell, alpha, sweeps, seed, ...) and backend
// (auto | vulkan | cpu), device, point_labels, layers, posterior_sweeps, posterior_temperature,
// sensor, temporal, odom_frame, tf_wait, warm_threads (node_settings.h).
using Parameters = std::vector<std::pair<std::string, std::string>>;
std::vector<std::string> parameter_names();

struct NodeOutput {
  const int8_t* occupancy = nullptr;  // cells x cells
  int cells = 0;                      // per side
  float cell_m = 0;                   // resolution
  float origin_m[2] = {0, 0};         // the grid's lower-left corner in the cloud's frame
  const uint8_t* points = nullptr;    // kLabelledPointStep bytes a point
  size_t point_count = 0;
  // Where the time went (ms): the PointCloud2 reader, the temporal fusion (0 without it), the
  // classifier, and the outputs (occupancy, labelled cloud, layers).
  double convert_ms = 0, fuse_ms = 0, classify_ms = 0, output_ms = 0;
  // classify_ms's parts (mrf::ScanTimings): the sensor frame (sensor, plane, levelling), the
  // cell features, the feature energies, the sweeps and the point labels, as `bench scans
  // --json` reports them, so that the node's and the bench's can be set side by side.
  struct ClassifyParts {
    double frame_ms = 0, features_ms = 0, energy_ms = 0, sweeps_ms = 0, point_labels_ms = 0;
  } classify_parts;
  bool fused = false;       // temporal and a pose: the earlier clouds' points were used
  size_t fused_points = 0;  // how many were added to the cloud's own
  size_t cells_per_class[4] = {0, 0, 0, 0};
  // With the layers parameter: the cell layers of `vkterrain classify --layers`
  // (host/mrf/outputs.h), cells x cells each in labels.npy's orientation (row 0 ahead, col 0
  // left); nullptr without it.
  const float* ground_height = nullptr;  // m, NaN without a ground reference
  const float* max_height = nullptr;     // m, NaN in an empty cell
  const int32_t* cell_points = nullptr;  // returns in the cell (point_count.npy)
  // With layers and posterior_sweeps > 0: cells x cells x 3 (road, rough, obstacle), the
  // fraction of the posterior sweeps each cell was drawn as each (posterior.npy); else nullptr.
  const float* posterior = nullptr;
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
  // sensor_to_odom: the cloud's pose for the temporal parameter (ignored without it).
  const NodeOutput* process(const Cloud2View& cloud, CloudError* error,
                            const RigidTransform* sensor_to_odom = nullptr);
  // process() in two steps, so that the grid goes out before the rest is made: the grid alone
  // (occupancy, cells_per_class, the timings but output_ms; points and layers not yet filled),
  // then finish_outputs() fills the labelled cloud and the layers of that cloud (output_ms
  // includes both steps' output work). process() is process_grid() + finish_outputs().
  const NodeOutput* process_grid(const Cloud2View& cloud, CloudError* error,
                                 const RigidTransform* sensor_to_odom = nullptr);
  const NodeOutput& finish_outputs();
  // True the first time a fault of this kind is seen (the node logs it then, once).
  bool first_of_kind(const CloudError& e);
  std::string backend() const;  // "cpu" or "vulkan" (auto settles on the first cloud)
  std::string device() const;
  std::string sensor() const;  // given, or detected on the first cloud ("unknown": no match)
  // The CPU path's threads: cpu_threads, or for 0 one a core less one (at least one), so that
  // roscpp's receive thread and the driver keep a core.
  int cpu_threads() const;
  bool point_labels() const;
  bool layers() const;
  bool temporal() const;
  std::string odom_frame() const;
  double tf_wait_s() const;
  size_t skipped() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vkt::ros
