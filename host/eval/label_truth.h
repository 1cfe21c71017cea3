// SPDX-License-Identifier: Apache-2.0
// Terrain truth of a grid from per-point semantic labels (SemanticKITTI learning ids,
// host/io/point_labels.h): the rule real scans are scored with (v1: issue 16, v2: issue 25).
//   point classes: ground-road = road, parking, sidewalk (9, 10, 11); ground-rough =
//     other-ground, terrain (12, 17); obstacle = vehicles, people, building, fence, vegetation,
//     trunk, pole, traffic-sign (1..8, 13..16, 18, 19); unlabeled (0) points count for nothing.
//   height test: an obstacle point counts when it is at most obstacle_max_height_m above the
//     ground; higher ones are "overhead" (canopies, roofs, signs over the road) and count for
//     nothing. v1: the ground is the sensor-frame level -sensor_height_m (2.0 m and 1.73 m:
//     z <= 0.27 m). v2: the LOCAL ground of the point's cell, the median z of the ground points
//     of the 5 x 5 cells around it; where there are none, of the 21 x 21 cells around; else
//     -sensor_height_m (so v2 is v1 where no ground was seen).
//   cell: obstacle with >= min_obstacle_points obstacle points; else road or rough by the
//     majority of its ground points (a tie goes to road); unknown (3) without points; kIgnored
//     when points fall in it but none of the above applies (only unlabeled or overhead points,
//     or a single low obstacle point and no ground point).
// Tilt: none is corrected. v1's height test is on the sensor-frame z, as issue 16's rule
// states; v2's local ground follows slopes, hills and ditches (host/grid/README.md "Truth from
// labels").
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"

namespace vkt::eval {

// Truth value of a cell that only unlabeled or overhead points fall in: left out of every
// evaluation and of training (eval, train).
constexpr uint8_t kIgnored = 255;

enum class PointClass : uint8_t { Unlabeled, GroundRoad, GroundRough, Obstacle };
PointClass point_class(uint8_t learning_id);  // by class only (no height test)
inline bool is_ground(uint8_t learning_id) {
  PointClass c = point_class(learning_id);
  return c == PointClass::GroundRoad || c == PointClass::GroundRough;
}

enum class TruthVersion : uint8_t { V1, V2 };

struct TruthRule {
  TruthVersion version = TruthVersion::V2;
  float sensor_height_m = 1.73f;
  float obstacle_max_height_m = 2.0f;
  int min_obstacle_points = 2;
  // v2's local ground windows: (2r+1) x (2r+1) cells, the near one first.
  static constexpr int kNearGroundRadius = 2, kFarGroundRadius = 10;
  // v1's limit, and v2's where no ground point is near: obstacle_max_height_m above the
  // sensor-frame level -sensor_height_m.
  float obstacle_max_z() const { return obstacle_max_height_m - sensor_height_m; }
};

// "v1" / "v2" and back; parse_truth_version throws std::invalid_argument naming the value.
TruthVersion parse_truth_version(const std::string& name);
const char* truth_version_name(TruthVersion v);

// The median of v (reordered): the middle value of the sorted values for an odd count, the
// mean (a + b) / 2 of the two middle ones, in float, for an even count (numpy.median of a
// float32 array); NaN for none.
float median_of(std::vector<float>& v);

// rows x cols truth (grid_spec.h orientation): 0 road, 1 rough, 2 obstacle, 3 unknown, kIgnored.
// Throws std::invalid_argument when the sizes differ.
std::vector<uint8_t> truth_from_point_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> learning_ids,
                                             const grid::GridSpec& grid,
                                             const TruthRule& rule = {});

}  // namespace vkt::eval
