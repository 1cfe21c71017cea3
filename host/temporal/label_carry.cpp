// SPDX-License-Identifier: Apache-2.0
#include "host/temporal/label_carry.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vkt::temporal {
namespace {

constexpr int64_t kEmpty = std::numeric_limits<int64_t>::min();
constexpr uint8_t kObstacle = 2, kUnknown = 3;

int64_t key_of(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xffffffff); }

}  // namespace

void LabelCarryOptions::validate(const grid::GridSpec& grid) const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("label carry: " + what); };
  const double diagonal = std::sqrt(2.0) * double(grid.cells_per_side()) * grid.cell_m;
  if (!(extent_m >= diagonal + 2 * grid.cell_m) || extent_m > 1000.0f)
    bad("store extent " + std::to_string(extent_m) + " m must cover the grid's diagonal (" +
        std::to_string(diagonal) + " m) and be at most 1000 m");
  if (strong_returns < 1 || strong_returns > 65535) bad("strong returns must be in [1, 65535]");
  if (max_age < 1 || max_age > 100000) bad("max age must be in [1, 100000] frames");
}

LabelCarry::LabelCarry(const LabelCarryOptions& options, const grid::GridSpec& grid)
    : o_(options), grid_(grid) {
  grid.validate();
  options.validate(grid);
  w_ = int(std::ceil(double(options.extent_m) / double(grid.cell_m)));
  n_ = grid.cells_per_side();
  const size_t slots = size_t(w_) * size_t(w_);
  key_.assign(slots, kEmpty);
  label_.assign(slots, kUnknown);
  given_.assign(slots, 0);
  own_.assign(size_t(n_) * size_t(n_), 0);
  out_.assign(size_t(n_) * size_t(n_), kUnknown);
  world_.resize(size_t(n_) * size_t(n_));
}

size_t LabelCarry::store_bytes() const {
  return key_.size() * sizeof(int64_t) + label_.size() + given_.size() * sizeof(uint32_t) +
         own_.size() * sizeof(uint16_t) + out_.size() + world_.size() * sizeof(world_[0]);
}

void LabelCarry::reset() {
  std::fill(key_.begin(), key_.end(), kEmpty);
  std::fill(given_.begin(), given_.end(), 0);
  frame_ = 0;
}

size_t LabelCarry::slot_of(int64_t i, int64_t j) const {
  // One division a coordinate (perf: the two of ((i % w + w) % w) showed in count_current).
  const int64_t w = w_;
  int64_t a = i % w, b = j % w;
  a += a < 0 ? w : 0;
  b += b < 0 ? w : 0;
  return size_t(a * w + b);
}

std::span<const uint8_t> LabelCarry::apply(std::span<const uint8_t> labels, int rows, int cols,
                                           std::span<const io::Point> scan,
                                           const io::Pose& sensor_to_world) {
  if (rows != n_ || cols != n_ || labels.size() != size_t(rows) * size_t(cols))
    throw std::invalid_argument("label carry: labels of " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " cells, the grid has " +
                                std::to_string(n_) + " x " + std::to_string(n_));
  if (!io::rigid_error(sensor_to_world).empty())
    throw std::invalid_argument("label carry: the pose is " + io::rigid_error(sensor_to_world));
  ++frame_;
  stats_ = {};
  std::fill(own_.begin(), own_.end(), 0);
  const grid::CellIndexer bin(grid_);
  for (const io::Point& q : scan) {  // the classifier's binning (grid::cell_index)
    const int64_t c = bin.index(q.x, q.y);
    if (c >= 0 && own_[size_t(c)] < 0xffff) ++own_[size_t(c)];
  }
  // Each cell's world cell first; then the carry from earlier frames, then what this frame
  // remembers (so a label given now is used from the next frame on).
  const io::Pose& p = sensor_to_world;
  const double inv = 1.0 / double(grid_.cell_m);
  for (int r = 0; r < n_; ++r) {
    const double x = grid_.cell_center_x(r);
    for (int c = 0; c < n_; ++c) {
      const double y = grid_.cell_center_y(c);
      const size_t cell = size_t(r) * size_t(n_) + size_t(c);
      world_[cell] = {int64_t(std::floor((p.r(0, 0) * x + p.r(0, 1) * y + p.t(0)) * inv)),
                      int64_t(std::floor((p.r(1, 0) * x + p.r(1, 1) * y + p.t(1)) * inv))};
    }
  }
  for (size_t cell = 0; cell < out_.size(); ++cell) {
    out_[cell] = labels[cell];
    if (own_[cell] != 0) continue;  // the frame's own returns speak for the cell
    const auto [i, j] = world_[cell];
    const size_t s = slot_of(i, j);
    if (key_[s] != key_of(i, j) || given_[s] == 0 || frame_ - given_[s] > uint32_t(o_.max_age))
      continue;
    const bool obstacle_over_a_label = label_[s] == kObstacle && labels[cell] != kUnknown;
    if (o_.rule == LabelCarryOptions::Rule::DrivableFirst && obstacle_over_a_label) continue;
    out_[cell] = label_[s];
    ++stats_.carried;
  }
  for (size_t cell = 0; cell < out_.size(); ++cell) {
    if (own_[cell] < uint32_t(o_.strong_returns) || labels[cell] == kUnknown) continue;
    const auto [i, j] = world_[cell];
    const size_t s = slot_of(i, j);
    key_[s] = key_of(i, j), label_[s] = labels[cell], given_[s] = frame_;
    ++stats_.remembered;
  }
  return out_;
}

}  // namespace vkt::temporal
