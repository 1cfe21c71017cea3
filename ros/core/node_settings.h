// SPDX-License-Identifier: Apache-2.0
// The node's settings (node_core.h's parameters, checked), and the occupancy conversion; C++20
// (the library's types), for node_core.cpp and the tests.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/mrf/classify_options.h"
#include "host/temporal/temporal_fusion.h"
#include "ros/core/node_core.h"

namespace vkt::ros {

inline constexpr int8_t kOccupancyRoad = 0, kOccupancyRough = 50, kOccupancyObstacle = 100,
                        kOccupancyUnknown = -1;
int8_t occupancy_of(uint8_t label);  // a class id (0 road .. 3 unknown) as an occupancy value

// labels (rows x cols, grid_spec.h orientation: row 0 ahead, col 0 left; square) into `out`,
// OccupancyGrid order: out[j * n + i] is the cell i along x, j along y from the lower-left
// corner, i.e. label(n - 1 - i, n - 1 - j). Throws std::invalid_argument for a grid that is not
// square or not rows x cols.
void occupancy_from_labels(std::span<const uint8_t> labels, int rows, int cols,
                           std::vector<int8_t>& out);

struct NodeSettings {
  mrf::ClassifyValues values;    // the classify options (model, grid_size, cell, ...)
  std::string backend = "auto";  // auto | vulkan | cpu
  int device = -1;               // a Vulkan device index (-1: the default rule)
  bool point_labels = true;      // also the labelled cloud
  bool layers = false;           // also the cell layers (ground height, max height, point count)
  std::string sensor = "auto";   // a sensor table name (host/sensors), or auto: detected once
  // With layers: the posterior layer from this many extra sweeps (classify --posterior-sweeps;
  // 0: none) at this temperature (0: the schedule's last).
  int posterior_sweeps = 32;
  float posterior_temperature = 0;
  // temporal: each cloud fused with the earlier ones (host/temporal, classify --temporal), moved
  // by the pose odom_frame -> the cloud's frame at its stamp (tf2), waited for up to tf_wait_s.
  bool temporal = false;
  std::string odom_frame = "odom";
  double tf_wait_s = 0.1;
  // With temporal: the store's decay and fill rule (classify's --temporal-max-age,
  // --temporal-fill-below, --temporal-fill-in, --temporal-points, --no-carve; the same defaults).
  temporal::TemporalOptions temporal_options;
  // The CPU path's threads woken as a cloud arrives and kept spinning until the classifier's
  // first job (WorkerPool::warm_for, at most 5 ms), instead of sleeping from the idle time
  // between clouds. Off by default: on the loaded 2-core VM it cost 25 ms a cloud at p50 (the
  // spinning thread takes the core the reader needs; perf/results/ros.md); a quiet machine with
  // spare cores is where it could pay.
  bool warm_threads = false;
};

// Sets one setting from its parameter name and text. Throws std::invalid_argument("<name>:
// <why>") for a bad value or an unknown name.
void set_node_setting(NodeSettings& s, const std::string& name, const std::string& text);

}  // namespace vkt::ros
