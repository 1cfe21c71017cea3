#include "host/grid/label_truth.h"

#include <array>
#include <stdexcept>
#include <string>

#include "host/grid/class_model.h"

namespace vkt::grid {

PointClass point_class(uint8_t id) {
  switch (id) {
    case 9:
    case 10:
    case 11: return PointClass::GroundRoad;
    case 12:
    case 17: return PointClass::GroundRough;
    case 0: return PointClass::Unlabeled;
    default: return id < 20 ? PointClass::Obstacle : PointClass::Unlabeled;
  }
}

std::vector<uint8_t> truth_from_point_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> ids, const GridSpec& grid,
                                             const TruthRule& rule) {
  if (points.size() != ids.size()) {
    throw std::invalid_argument(std::to_string(ids.size()) + " labels for " +
                                std::to_string(points.size()) + " points");
  }
  const int n = grid.cells_per_side();
  // per cell: points, road points, rough points, low obstacle points
  std::vector<std::array<uint32_t, 4>> tally(size_t(n) * size_t(n), {0, 0, 0, 0});
  const float max_z = rule.obstacle_max_z();
  for (size_t i = 0; i < points.size(); ++i) {
    const io::Point& p = points[i];
    const int64_t c = cell_index(grid, p.x, p.y);
    if (c < 0 || !std::isfinite(p.z)) continue;
    auto& t = tally[size_t(c)];
    ++t[0];
    switch (point_class(ids[i])) {
      case PointClass::GroundRoad: ++t[1]; break;
      case PointClass::GroundRough: ++t[2]; break;
      case PointClass::Obstacle:
        if (p.z <= max_z) ++t[3];
        break;
      case PointClass::Unlabeled: break;
    }
  }
  std::vector<uint8_t> truth(tally.size());
  for (size_t c = 0; c < tally.size(); ++c) {
    const auto& t = tally[c];
    if (t[0] == 0) {
      truth[c] = kUnknown;
    } else if (t[3] >= uint32_t(rule.min_obstacle_points)) {
      truth[c] = kObstacle;
    } else if (t[1] + t[2] > 0) {
      truth[c] = t[1] >= t[2] ? kRoad : kRough;
    } else {
      truth[c] = kIgnored;
    }
  }
  return truth;
}

}  // namespace vkt::grid
