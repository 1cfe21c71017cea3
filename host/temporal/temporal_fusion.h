// SPDX-License-Identifier: Apache-2.0
// Terrain over a drive (issue 27): the points of earlier scans, kept in a world-fixed scrolling
// store and moved into the current sensor frame by the poses, are added to the current scan
// before it is classified. The classifier is unchanged, so its CPU and Vulkan paths stay
// bit-identical on the fused points as they are on a single scan (host/temporal/README.md).
//
//   vkt::temporal::TemporalFusion fusion({}, options.grid);
//   for (k...) {
//     auto points = fusion.fuse(scan_k, pose_k);   // scan_k first, then the fused points
//     classifier.classify(points);                 // labels in scan k's sensor-centred grid
//   }
//
// The store: W x W world cells of cell_m (W = ceil(extent_m / cell_m)), a cell at world index
// (i, j) in slot (i mod W, j mod W), tagged with (i, j) so that a slot reused after the vehicle
// moved on is recognised and emptied (the store scrolls; its size never changes). Each cell
// keeps at most points_per_cell points, freshest frame first. What decays (fuse()):
//   age:   a point older than max_age frames is dropped;
//   carve: a stored point in whose direction (a bin of the current scan's range image, 2048
//          azimuths x 0.4 deg of elevation) the current scan's nearest return lies more than
//          carve_margin_m + 5 % beyond it is in free space now (a beam passed through it) and
//          is dropped, except the points within ground_keep_m of the cell's lowest stored point
//          (the ground a grazing beam passes just above stays);
//   seen:  a stored point goes to the classifier only if the sensor cell it falls into (fill_in
//          Sensor, the default) or its world cell (World) holds fewer than fill_below returns of
//          the current scan (the current scan speaks for the cells it sees); a world cell the
//          scan hits at all has its stored points replaced by the scan's (mix_frames: kept
//          behind them, freshest first).
// A moving object's points therefore vanish once a beam passes through where it was, once its
// cell is seen again, or after max_age frames. Memory: fixed at construction (store, scratch and
// the output buffer sized for max_scan_points), no allocation per frame after the first.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "host/io/sequence.h"

namespace vkt::temporal {

// Where fill_below counts the current scan's returns: in the world cell a stored point lies in
// (world: the first rule; a world cell the scan hits in one corner keeps its points out of all
// the sensor cells it overlaps), in the sensor cell it falls into (sensor), or both must hold.
enum class FillRule { World, Sensor, Both };

struct TemporalOptions {
  float extent_m = 150.0f;  // store side; at least the grid's diagonal (checked)
  int points_per_cell = 8;  // per world cell of the grid's cell size
  int max_age = 10;         // frames a point is kept
  int fill_below = 2;       // fuse into cells with fewer current returns than this
  FillRule fill_in = FillRule::Sensor;
  float carve_margin_m = 0.5f;  // plus 5 % of the range
  float ground_keep_m = 0.2f;
  bool carve = true;
  bool mix_frames = false;  // keep older points behind a cell's current ones (else: replaced)
  // Stored points go to the classifier only within this horizontal range of the sensor (they
  // stay in the store beyond it): the classifier's time grows with the cells it is given, and
  // the far fused cells are the most (host/temporal/README.md "Time"). +inf: the whole grid.
  float use_range_m = INFINITY;
  // Throws std::invalid_argument naming the value.
  void validate(const grid::GridSpec& grid) const;
};

struct FusionStats {
  size_t scan = 0, fused = 0;   // points of the scan, fused points appended after them
  size_t stored = 0;            // points in the store after the update
  size_t aged = 0, carved = 0;  // points dropped this frame
};

class TemporalFusion {
 public:
  TemporalFusion(const TemporalOptions& options, const grid::GridSpec& grid);

  // The scan (sensor frame) followed by the stored points that fall in the grid around it, in
  // the scan's sensor frame; then the store takes the scan's points. Valid until the next call.
  std::span<const io::Point> fuse(std::span<const io::Point> scan, const io::Pose& sensor_to_world);
  const FusionStats& stats() const { return stats_; }
  size_t store_bytes() const;  // the fixed store and scratch
  void reset();                // forget every frame

 private:
  size_t slot_of(int64_t i, int64_t j) const;
  void count_current(std::span<const io::Point> world);
  void count_sensor_cells(std::span<const io::Point> scan);
  int bin_of(const io::Point& sensor_point, float& range) const;
  void build_range_image(std::span<const io::Point> scan);
  bool seen_through(const io::Point& sensor_point) const;
  void emit_and_decay(const io::Pose& world_to_sensor);
  void store_current(std::span<const io::Point> world);

  TemporalOptions o_;
  grid::GridSpec grid_;
  int w_ = 0, k_ = 0;
  uint32_t frame_ = 0;
  // The store, one entry a slot (key = world cell tag) and k_ point places a slot.
  std::vector<int64_t> key_;
  std::vector<uint8_t> count_;
  std::vector<io::Point> pts_;
  std::vector<uint32_t> born_;
  // Per-frame scratch, one a slot: the current scan's returns, the start of its current points
  // in order_; the current scan's range image (nearest return per direction bin).
  std::vector<uint32_t> cur_, start_;
  std::vector<uint16_t> own_;  // the current scan's returns per sensor cell (saturating)
  static constexpr int kAzimuthBins = 2048, kElevationBins = 96;
  static constexpr float kTanLow = -0.52f, kTanStep = 0.007f;  // -27.5 .. +6 deg, 0.4 deg
  std::vector<float> image_;
  std::vector<uint32_t> order_;  // current points sorted by slot
  std::vector<uint32_t> slot_;   // each current point's slot (count_current), or none
  std::vector<io::Point> world_, out_;
  FusionStats stats_;
};

}  // namespace vkt::temporal
