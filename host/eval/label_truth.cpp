// SPDX-License-Identifier: Apache-2.0
#include "host/eval/label_truth.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "host/grid/class_model.h"

namespace vkt::eval {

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

TruthVersion parse_truth_version(const std::string& name) {
  if (name == "v1") return TruthVersion::V1;
  if (name == "v2") return TruthVersion::V2;
  throw std::invalid_argument("truth rule '" + name + "' is not v1 or v2");
}

const char* truth_version_name(TruthVersion v) { return v == TruthVersion::V1 ? "v1" : "v2"; }

float median_of(std::vector<float>& v) {
  if (v.empty()) return std::numeric_limits<float>::quiet_NaN();
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(mid), v.end());
  const float upper = v[mid];
  if (v.size() % 2) return upper;
  const float lower = *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(mid));
  return (lower + upper) / 2.0f;
}

namespace {

// The z of every ground point, grouped by cell (a counting sort): cell c's are
// z[start[c] .. start[c + 1]).
struct GroundByCell {
  std::vector<uint32_t> start;
  std::vector<float> z;
};

GroundByCell ground_by_cell(std::span<const io::Point> points, std::span<const int64_t> cell_of,
                            std::span<const uint8_t> ids, size_t cells) {
  GroundByCell g;
  g.start.assign(cells + 1, 0);
  for (size_t i = 0; i < points.size(); ++i)
    if (cell_of[i] >= 0 && is_ground(ids[i])) ++g.start[size_t(cell_of[i]) + 1];
  for (size_t c = 0; c < cells; ++c) g.start[c + 1] += g.start[c];
  g.z.resize(g.start[cells]);
  std::vector<uint32_t> next(g.start.begin(), g.start.end() - 1);
  for (size_t i = 0; i < points.size(); ++i)
    if (cell_of[i] >= 0 && is_ground(ids[i])) g.z[next[size_t(cell_of[i])]++] = points[i].z;
  return g;
}

// Median ground z of the (2r+1) x (2r+1) cells around (row, col), clipped to the grid; NaN
// when they hold no ground point.
float window_median(const GroundByCell& g, int n, int row, int col, int r,
                    std::vector<float>& scratch) {
  scratch.clear();
  for (int y = std::max(0, row - r); y <= std::min(n - 1, row + r); ++y) {
    const size_t first = size_t(y) * size_t(n);
    const size_t lo = g.start[first + size_t(std::max(0, col - r))];
    const size_t hi = g.start[first + size_t(std::min(n - 1, col + r)) + 1];
    scratch.insert(scratch.end(), g.z.begin() + std::ptrdiff_t(lo),
                   g.z.begin() + std::ptrdiff_t(hi));
  }
  return median_of(scratch);
}

// The highest z at which an obstacle point of each cell counts. v1: one level for every cell.
// v2: obstacle_max_height_m above the cell's local ground, computed only for the cells that
// hold obstacle points (the others never read it).
std::vector<float> obstacle_limits(std::span<const io::Point> points,
                                   std::span<const int64_t> cell_of, std::span<const uint8_t> ids,
                                   int n, const TruthRule& rule) {
  const size_t cells = size_t(n) * size_t(n);
  std::vector<float> limit(cells, rule.obstacle_max_z());
  if (rule.version == TruthVersion::V1) return limit;
  std::vector<uint8_t> needed(cells, 0);
  for (size_t i = 0; i < points.size(); ++i)
    if (cell_of[i] >= 0 && point_class(ids[i]) == PointClass::Obstacle)
      needed[size_t(cell_of[i])] = 1;
  const GroundByCell g = ground_by_cell(points, cell_of, ids, cells);
  std::vector<float> scratch;
  for (size_t c = 0; c < cells; ++c) {
    if (!needed[c]) continue;
    const int row = int(c / size_t(n)), col = int(c % size_t(n));
    float ground = window_median(g, n, row, col, TruthRule::kNearGroundRadius, scratch);
    if (std::isnan(ground))
      ground = window_median(g, n, row, col, TruthRule::kFarGroundRadius, scratch);
    if (!std::isnan(ground)) limit[c] = ground + rule.obstacle_max_height_m;
  }
  return limit;
}

}  // namespace

std::vector<uint8_t> truth_from_point_labels(std::span<const io::Point> points,
                                             std::span<const uint8_t> ids,
                                             const grid::GridSpec& grid, const TruthRule& rule) {
  if (points.size() != ids.size()) {
    throw std::invalid_argument(std::to_string(ids.size()) + " labels for " +
                                std::to_string(points.size()) + " points");
  }
  const int n = grid.cells_per_side();
  // Points outside the grid or without a finite z count for nothing (-1).
  std::vector<int64_t> cell_of(points.size());
  const grid::CellIndexer indexer(grid);
  for (size_t i = 0; i < points.size(); ++i) {
    const io::Point& p = points[i];
    cell_of[i] = std::isfinite(p.z) ? indexer.index(p.x, p.y) : -1;
  }
  const std::vector<float> limit = obstacle_limits(points, cell_of, ids, n, rule);
  // per cell: points, road points, rough points, low obstacle points
  std::vector<std::array<uint32_t, 4>> tally(size_t(n) * size_t(n), {0, 0, 0, 0});
  for (size_t i = 0; i < points.size(); ++i) {
    if (cell_of[i] < 0) continue;
    const size_t c = size_t(cell_of[i]);
    auto& t = tally[c];
    ++t[0];
    switch (point_class(ids[i])) {
      case PointClass::GroundRoad: ++t[1]; break;
      case PointClass::GroundRough: ++t[2]; break;
      case PointClass::Obstacle:
        if (points[i].z <= limit[c]) ++t[3];
        break;
      case PointClass::Unlabeled: break;
    }
  }
  std::vector<uint8_t> truth(tally.size());
  for (size_t c = 0; c < tally.size(); ++c) {
    const auto& t = tally[c];
    if (t[0] == 0) {
      truth[c] = grid::kUnknown;
    } else if (t[3] >= uint32_t(rule.min_obstacle_points)) {
      truth[c] = grid::kObstacle;
    } else if (t[1] + t[2] > 0) {
      truth[c] = t[1] >= t[2] ? grid::kRoad : grid::kRough;
    } else {
      truth[c] = kIgnored;
    }
  }
  return truth;
}

}  // namespace vkt::eval
