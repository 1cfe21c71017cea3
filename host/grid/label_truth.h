// Terrain truth of a grid from per-point semantic labels (SemanticKITTI learning ids,
// host/io/point_labels.h): the rule real scans are scored with (issue 16).
//   point classes: ground-road = road, parking, sidewalk (9, 10, 11); ground-rough =
//     other-ground, terrain (12, 17); obstacle = vehicles, people, building, fence, vegetation,
//     trunk, pole, traffic-sign (1..8, 13..16, 18, 19) at most obstacle_max_height_m above the
//     ground, i.e. z <= obstacle_max_height_m - sensor_height_m in the sensor frame (2.0 m and
//     1.73 m: z <= 0.27 m); higher obstacle points are "overhead" (canopies, roofs, signs over
//     the road) and count for nothing; unlabeled (0) points count for nothing.
//   cell: obstacle with >= min_obstacle_points obstacle points; else road or rough by the
//     majority of its ground points (a tie goes to road); unknown (3) without points; kIgnored
//     when points fall in it but none of the above applies (only unlabeled or overhead points,
//     or a single low obstacle point and no ground point).
// Tilt: none is corrected. The height test is on the sensor-frame z, as the scoring rule states;
// on KITTI the sensor is mounted level and the roads of the dev scans are within ~1 degree of
// it (host/grid/README.md "Truth from labels" says what that costs at range).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"

namespace vkt::grid {

// Truth value of a cell that only unlabeled or overhead points fall in: left out of every
// evaluation and of training (eval, train).
constexpr uint8_t kIgnored = 255;

enum class PointClass : uint8_t { Unlabeled, GroundRoad, GroundRough, Obstacle };
PointClass point_class(uint8_t learning_id);  // by class only (no height test)
inline bool is_ground(uint8_t learning_id) {
  PointClass c = point_class(learning_id);
  return c == PointClass::GroundRoad || c == PointClass::GroundRough;
}

struct TruthRule {
  float sensor_height_m = 1.73f;
  float obstacle_max_height_m = 2.0f;
  int min_obstacle_points = 2;
  float obstacle_max_z() const { return obstacle_max_height_m - sensor_height_m; }
};

// rows x cols truth (grid_spec.h orientation): 0 road, 1 rough, 2 obstacle, 3 unknown, kIgnored.
// Throws std::invalid_argument when the sizes differ.
std::vector<uint8_t> truth_from_point_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> learning_ids,
                                             const GridSpec& grid, const TruthRule& rule = {});

}  // namespace vkt::grid
