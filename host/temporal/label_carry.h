// SPDX-License-Identifier: Apache-2.0
// The previous labels as a prior (issue 27), in its strongest form: a cell of the current
// frame that holds none of the frame's own returns (its evidence, if any, is fused points of
// earlier frames only) takes the label its world cell got when a frame last saw it well (at
// least strong_returns own returns there), if that is at most max_age frames ago; otherwise the
// classifier's label stays. Only labels the classifier gave from a frame's own returns are
// remembered, never a carried one, so a label lives max_age frames after its last good look and
// then gives way (the decay). Applied to the labels after the classifier, on the host: the CPU
// and Vulkan paths give the same labels before it, so they give the same labels after it.
// Cells with own returns are never changed, so the per-point labels of the frame's own points
// (point_labels.npy) and their ground F1 do not change either.
//
//   LabelCarry carry(options, grid);
//   for (k...) {
//     auto in = fusion.fuse(scan_k, pose_k);
//     const auto& r = classifier.classify(in);
//     auto labels = carry.apply(r.labels, r.rows, r.cols, scan_k, pose_k);
//   }
//
// The store: W x W world cells of the grid's cell size (W = ceil(extent_m / cell_m)), slot
// (i mod W, j mod W) tagged with the world cell, as TemporalFusion's: fixed size, it scrolls.
// A sensor cell's world cell is that of its centre (at the sensor's height) moved by the pose.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "host/io/sequence.h"

namespace vkt::temporal {

struct LabelCarryOptions {
  float extent_m = 150.0f;  // store side; at least the grid's diagonal (checked)
  int strong_returns = 4;   // own returns a cell needs for its label to be remembered
  int max_age = 10;         // frames a remembered label is used after it was given
  // How a remembered obstacle is used: in any cell without own returns (Any), or only where the
  // classifier left the cell unknown (DrivableFirst: a remembered road or rough label replaces
  // the classifier's label, a remembered obstacle only fills a cell without any input; the
  // false obstacles of fused-only cells are what costs precision, host/temporal/README.md).
  // DrivableFirst was the more precise on the training folds, real and simulated.
  enum class Rule { Any, DrivableFirst } rule = Rule::DrivableFirst;
  // Throws std::invalid_argument naming the value.
  void validate(const grid::GridSpec& grid) const;
};

struct CarryStats {
  size_t carried = 0;     // cells of the last frame whose label came from the store
  size_t remembered = 0;  // cells of the last frame whose label went into the store
};

class LabelCarry {
 public:
  LabelCarry(const LabelCarryOptions& options, const grid::GridSpec& grid);

  // labels: the classifier's rows x cols labels of the frame (0 road, 1 rough, 2 obstacle,
  // 3 unknown) in its sensor grid; scan: the frame's own points (sensor frame, not the fused
  // ones). Returns the labels with the carried ones in; valid until the next call. Throws
  // std::invalid_argument for a grid of another size or a non-rigid pose.
  std::span<const uint8_t> apply(std::span<const uint8_t> labels, int rows, int cols,
                                 std::span<const io::Point> scan, const io::Pose& sensor_to_world);
  const CarryStats& stats() const { return stats_; }
  size_t store_bytes() const;
  void reset();  // forget every frame (a new drive)

 private:
  size_t slot_of(int64_t i, int64_t j) const;

  LabelCarryOptions o_;
  grid::GridSpec grid_;
  int w_ = 0, n_ = 0;
  uint32_t frame_ = 0;
  std::vector<int64_t> key_;     // the world cell a slot holds
  std::vector<uint8_t> label_;   // its remembered label
  std::vector<uint32_t> given_;  // the frame that gave it (0: none)
  std::vector<uint16_t> own_;    // the frame's own returns per sensor cell (saturating)
  std::vector<uint8_t> out_;
  std::vector<std::pair<int64_t, int64_t>> world_;  // each sensor cell's world cell
  CarryStats stats_;
};

}  // namespace vkt::temporal
