// SPDX-License-Identifier: Apache-2.0
#include "host/temporal/temporal_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vkt::temporal {
namespace {

constexpr int64_t kEmpty = std::numeric_limits<int64_t>::min();
constexpr float kNoBeam = std::numeric_limits<float>::infinity();

int64_t key_of(int64_t i, int64_t j) { return (i << 32) ^ (j & 0xffffffff); }

bool finite(const io::Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}

}  // namespace

void TemporalOptions::validate(const grid::GridSpec& grid) const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("temporal: " + what); };
  const double diagonal = std::sqrt(2.0) * double(grid.cells_per_side()) * grid.cell_m;
  if (!(extent_m >= diagonal + 2 * grid.cell_m) || extent_m > 1000.0f)
    bad("store extent " + std::to_string(extent_m) + " m must cover the grid's diagonal (" +
        std::to_string(diagonal) + " m) and be at most 1000 m");
  if (points_per_cell < 1 || points_per_cell > 64) bad("points per cell must be in [1, 64]");
  if (max_age < 1 || max_age > 100000) bad("max age must be in [1, 100000] frames");
  if (fill_below < 1 || fill_below > 65535) bad("fill below must be in [1, 65535]");
  if (!(carve_margin_m >= 0 && carve_margin_m < 10)) bad("carve margin must be in [0, 10) m");
  if (!(ground_keep_m >= 0 && ground_keep_m < 10)) bad("ground keep must be in [0, 10) m");
  if (!(carve_stop_m >= 0 && carve_stop_m < 100)) bad("carve stop must be in [0, 100) m");
}

TemporalFusion::TemporalFusion(const TemporalOptions& options, const grid::GridSpec& grid)
    : o_(options), grid_(grid) {
  grid.validate();
  options.validate(grid);
  w_ = int(std::ceil(double(options.extent_m) / double(grid.cell_m)));
  k_ = options.points_per_cell;
  const size_t slots = size_t(w_) * size_t(w_);
  key_.assign(slots, kEmpty);
  count_.assign(slots, 0);
  pts_.resize(slots * size_t(k_));
  born_.resize(slots * size_t(k_));
  cur_.assign(slots, 0);
  start_.assign(slots + 1, 0);
  beam_.assign(slots, kNoBeam);
}

size_t TemporalFusion::store_bytes() const {
  return key_.size() * sizeof(int64_t) + count_.size() + pts_.size() * sizeof(io::Point) +
         born_.size() * sizeof(uint32_t) + (cur_.size() + start_.size()) * sizeof(uint32_t) +
         beam_.size() * sizeof(float);
}

void TemporalFusion::reset() {
  std::fill(key_.begin(), key_.end(), kEmpty);
  std::fill(count_.begin(), count_.end(), 0);
  frame_ = 0;
}

size_t TemporalFusion::slot_of(int64_t i, int64_t j) const {
  const int64_t w = w_;
  return size_t(((i % w + w) % w) * w + (j % w + w) % w);
}

std::span<const io::Point> TemporalFusion::fuse(std::span<const io::Point> scan,
                                                const io::Pose& sensor_to_world) {
  if (!io::rigid_error(sensor_to_world).empty())
    throw std::invalid_argument("temporal: the pose is " + io::rigid_error(sensor_to_world));
  ++frame_;
  stats_ = {};
  stats_.scan = scan.size();
  world_.resize(scan.size());
  for (size_t i = 0; i < scan.size(); ++i) world_[i] = io::apply(sensor_to_world, scan[i]);
  out_.assign(scan.begin(), scan.end());
  count_current(world_);
  const io::Point origin{float(sensor_to_world.t(0)), float(sensor_to_world.t(1)),
                         float(sensor_to_world.t(2)), 0.0f};
  std::fill(beam_.begin(), beam_.end(), kNoBeam);
  if (o_.carve) carve(world_, origin);
  emit_and_decay(io::inverse(sensor_to_world));
  store_current(world_);
  stats_.fused = out_.size() - scan.size();
  return out_;
}

// Current returns per slot; a slot that holds another world cell (the vehicle moved on by
// the store's extent) is emptied and given to this one.
void TemporalFusion::count_current(std::span<const io::Point> world) {
  std::fill(cur_.begin(), cur_.end(), 0);
  const float inv = grid_.inv_cell();
  for (const io::Point& p : world) {
    if (!finite(p)) continue;
    const int64_t i = int64_t(std::floor(p.x * inv)), j = int64_t(std::floor(p.y * inv));
    const size_t s = slot_of(i, j);
    if (key_[s] != key_of(i, j)) key_[s] = key_of(i, j), count_[s] = 0;
    ++cur_[s];
  }
}

// Lowest beam height over every stored cell a beam crosses (a 2-D Amanatides-Woo walk of the
// beam's horizontal projection), stopping carve_stop_m short of its return.
void TemporalFusion::carve(std::span<const io::Point> world, const io::Point& o) {
  const double cell = grid_.cell_m, reach = 0.5 * double(w_) * cell;
  for (const io::Point& p : world) {
    if (!finite(p)) continue;
    const double dx = double(p.x) - o.x, dy = double(p.y) - o.y;
    const double len = std::hypot(dx, dy), end = std::min(len - o_.carve_stop_m, reach);
    if (end <= 0) continue;
    const double ux = dx / len, uy = dy / len, slope = (double(p.z) - o.z) / len;
    int64_t i = int64_t(std::floor(o.x / cell)), j = int64_t(std::floor(o.y / cell));
    const int si = ux > 0 ? 1 : -1, sj = uy > 0 ? 1 : -1;
    const double inf = std::numeric_limits<double>::infinity();
    const double tdi = ux != 0 ? cell / std::abs(ux) : inf,
                 tdj = uy != 0 ? cell / std::abs(uy) : inf;
    double ti = ux != 0 ? (double(i + (si > 0)) * cell - o.x) / ux : inf;
    double tj = uy != 0 ? (double(j + (sj > 0)) * cell - o.y) / uy : inf;
    double t = 0;
    while (t < end) {
      const double tn = std::min({ti, tj, end});
      const size_t s = slot_of(i, j);
      if (count_[s] && key_[s] == key_of(i, j)) {
        const float zlow = float(o.z + slope * (slope < 0 ? tn : t));
        beam_[s] = std::min(beam_[s], zlow);
      }
      t = tn;
      if (ti <= tj)
        i += si, ti += tdi;
      else
        j += sj, tj += tdj;
    }
  }
}

// Drops the aged and carved points of every slot and appends the rest, moved into the sensor
// frame, where the current scan left the cell (nearly) empty and the point lies in the grid.
void TemporalFusion::emit_and_decay(const io::Pose& world_to_sensor) {
  const float half = grid_.half_extent();
  const uint32_t fill = uint32_t(o_.fill_below);
  for (size_t s = 0; s < key_.size(); ++s) {
    if (!count_[s]) continue;
    io::Point* p = &pts_[s * size_t(k_)];
    uint32_t* born = &born_[s * size_t(k_)];
    int n = 0;
    float lowest = kNoBeam;
    for (int k = 0; k < count_[s]; ++k) {
      if (frame_ - born[k] > uint32_t(o_.max_age)) {
        ++stats_.aged;
        continue;
      }
      p[n] = p[k], born[n] = born[k], lowest = std::min(lowest, p[n].z), ++n;
    }
    int kept = 0;
    for (int k = 0; k < n; ++k) {
      const bool under_beam = p[k].z > beam_[s] - o_.carve_margin_m;
      if (under_beam && p[k].z > lowest + o_.ground_keep_m) {
        ++stats_.carved;
        continue;
      }
      p[kept] = p[k], born[kept] = born[k], ++kept;
    }
    count_[s] = uint8_t(kept);
    if (cur_[s] >= fill) continue;
    for (int k = 0; k < kept; ++k) {
      const io::Point q = io::apply(world_to_sensor, p[k]);
      if (std::abs(q.x) < half && std::abs(q.y) < half) out_.push_back(q);
    }
  }
}

// The current points go in front of each cell's list (at most points_per_cell of them, evenly
// spaced through the cell's returns); the freshest stored points fill what is left.
void TemporalFusion::store_current(std::span<const io::Point> world) {
  const float inv = grid_.inv_cell();
  start_[0] = 0;
  for (size_t s = 0; s < cur_.size(); ++s) start_[s + 1] = start_[s] + cur_[s];
  order_.resize(start_.back());
  std::vector<uint32_t>& fill = cur_;  // reused as the running position per slot
  for (size_t s = 0; s < cur_.size(); ++s) fill[s] = start_[s];
  for (size_t i = 0; i < world.size(); ++i) {
    const io::Point& p = world[i];
    if (!finite(p)) continue;
    const size_t s = slot_of(int64_t(std::floor(p.x * inv)), int64_t(std::floor(p.y * inv)));
    order_[fill[s]++] = uint32_t(i);
  }
  io::Point keep_p[64];
  uint32_t keep_b[64];
  stats_.stored = 0;
  for (size_t s = 0; s < cur_.size(); ++s) {
    const uint32_t n = start_[s + 1] - start_[s];
    if (n) {
      const uint32_t m = std::min<uint32_t>(n, uint32_t(k_));
      int c = 0;
      for (uint32_t k = 0; k < m; ++k)
        keep_p[c] = world[order_[start_[s] + uint64_t(k) * n / m]], keep_b[c++] = frame_;
      io::Point* p = &pts_[s * size_t(k_)];
      uint32_t* born = &born_[s * size_t(k_)];
      for (int k = 0; k < count_[s] && c < k_; ++k) keep_p[c] = p[k], keep_b[c++] = born[k];
      std::copy(keep_p, keep_p + c, p);
      std::copy(keep_b, keep_b + c, born);
      count_[s] = uint8_t(c);
    }
    stats_.stored += count_[s];
  }
}

}  // namespace vkt::temporal
