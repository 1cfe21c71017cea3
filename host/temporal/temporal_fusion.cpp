// SPDX-License-Identifier: Apache-2.0
#include "host/temporal/temporal_fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vkt::temporal {
namespace {

constexpr int64_t kEmpty = std::numeric_limits<int64_t>::min();
constexpr float kNoBeam = std::numeric_limits<float>::infinity();
constexpr uint32_t kNoSlot = std::numeric_limits<uint32_t>::max();

// atan2(y, x) / (2 pi) + 0.5 in [0, 1], from an odd polynomial of degree 11 for atan on [0, 1]
// (fitted here; error under 2e-6 rad, the azimuth bins are 3e-3 rad wide): libm's atan2f was
// about a sixth of the fusion's time (perf). Needs (x, y) != (0, 0).
float azimuth_turns(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float a = std::min(ax, ay) / std::max(ax, ay), s = a * a;
  float r = -0.0117191058f;
  for (float c : {0.0526472852f, -0.116426431f, 0.193540365f, -0.332622826f, 0.999977231f})
    r = r * s + c;
  r *= a;
  if (ay > ax) r = 1.57079637f - r;
  if (x < 0) r = 3.14159274f - r;
  if (y < 0) r = -r;
  return r * (0.5f / std::numbers::pi_v<float>)+0.5f;
}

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
  if (!(use_range_m > 0)) bad("use range must be > 0 m (inf: the whole grid)");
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
  image_.assign(size_t(kAzimuthBins) * kElevationBins, kNoBeam);
  if (o_.fill_in != FillRule::World) {
    const size_t n = size_t(grid.cells_per_side());
    own_.assign(n * n, 0);
  }
}

size_t TemporalFusion::store_bytes() const {
  return key_.size() * sizeof(int64_t) + count_.size() + pts_.size() * sizeof(io::Point) +
         born_.size() * sizeof(uint32_t) + (cur_.size() + start_.size()) * sizeof(uint32_t) +
         image_.size() * sizeof(float) + own_.size() * sizeof(uint16_t);
}

void TemporalFusion::reset() {
  std::fill(key_.begin(), key_.end(), kEmpty);
  std::fill(count_.begin(), count_.end(), 0);
  frame_ = 0;
}

size_t TemporalFusion::slot_of(int64_t i, int64_t j) const {
  // One division a coordinate (perf: the two of ((i % w + w) % w) showed in count_current).
  const int64_t w = w_;
  int64_t a = i % w, b = j % w;
  a += a < 0 ? w : 0;
  b += b < 0 ? w : 0;
  return size_t(a * w + b);
}

std::span<const io::Point> TemporalFusion::fuse(std::span<const io::Point> scan,
                                                const io::Pose& sensor_to_world) {
  if (!io::rigid_error(sensor_to_world).empty())
    throw std::invalid_argument("temporal: the pose is " + io::rigid_error(sensor_to_world));
  ++frame_;
  stats_ = {};
  stats_.scan = scan.size();
  // world_ and slot_ only grow: resize() to a scan's size zeroed the tail again whenever a scan
  // was larger than the one before (perf: std::vector's default_append, 1.5 % of a frame).
  if (world_.size() < scan.size()) world_.resize(scan.size()), slot_.resize(scan.size());
  const std::span<io::Point> world(world_.data(), scan.size());
  for (size_t i = 0; i < scan.size(); ++i) world[i] = io::apply(sensor_to_world, scan[i]);
  out_.assign(scan.begin(), scan.end());
  count_current(world);
  if (o_.fill_in != FillRule::World) count_sensor_cells(scan);
  if (o_.carve) build_range_image(scan);
  emit_and_decay(io::inverse(sensor_to_world));
  store_current(world);
  stats_.fused = out_.size() - scan.size();
  return out_;
}

// Current returns per slot; a slot that holds another world cell (the vehicle moved on by
// the store's extent) is emptied and given to this one.
void TemporalFusion::count_current(std::span<const io::Point> world) {
  std::fill(cur_.begin(), cur_.end(), 0);
  const float inv = grid_.inv_cell();
  for (size_t k = 0; k < world.size(); ++k) {
    const io::Point& p = world[k];
    slot_[k] = kNoSlot;
    if (!finite(p)) continue;
    const int64_t i = int64_t(std::floor(p.x * inv)), j = int64_t(std::floor(p.y * inv));
    const size_t s = slot_of(i, j);
    slot_[k] = uint32_t(s);
    if (key_[s] != key_of(i, j)) key_[s] = key_of(i, j), count_[s] = 0;
    ++cur_[s];
  }
}

// Current returns per sensor cell (the classifier's binning, grid::cell_index).
void TemporalFusion::count_sensor_cells(std::span<const io::Point> scan) {
  std::fill(own_.begin(), own_.end(), 0);
  const grid::CellIndexer bin(grid_);
  for (const io::Point& q : scan) {
    const int64_t c = bin.index(q.x, q.y);
    if (c >= 0 && own_[size_t(c)] < 0xffff) ++own_[size_t(c)];
  }
}

// The range image of the current scan: per direction bin (azimuth x tangent of elevation),
// the nearest return. A stored point whose direction holds a return well beyond it lies where
// a beam of this scan passed through: free space now.
int TemporalFusion::bin_of(const io::Point& q, float& range) const {
  const float rho = std::sqrt(q.x * q.x + q.y * q.y);
  range = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z);
  if (!(rho > 0.1f)) return -1;
  const float tan_el = q.z / rho;
  const int e = int(std::floor((tan_el - kTanLow) * (1.0f / kTanStep)));
  if (e < 0 || e >= kElevationBins) return -1;
  const float az = azimuth_turns(q.y, q.x);
  const int a = std::min(kAzimuthBins - 1, int(az * float(kAzimuthBins)));
  return e * kAzimuthBins + a;
}

void TemporalFusion::build_range_image(std::span<const io::Point> scan) {
  std::fill(image_.begin(), image_.end(), kNoBeam);
  for (const io::Point& q : scan) {
    if (!finite(q)) continue;
    float range = 0;
    const int b = bin_of(q, range);
    if (b >= 0) image_[size_t(b)] = std::min(image_[size_t(b)], range);
  }
}

bool TemporalFusion::seen_through(const io::Point& q) const {
  float range = 0;
  const int b = bin_of(q, range);
  return b >= 0 && image_[size_t(b)] > range * 1.05f + o_.carve_margin_m;
}

// Drops the aged and carved points and appends the rest, moved into the sensor frame, where they
// lie in the grid and the fill rule lets them in. (With the world rule, slots the scan fills are
// skipped: store_current replaces their points.)
void TemporalFusion::emit_and_decay(const io::Pose& world_to_sensor) {
  const float half = grid_.half_extent();
  const uint32_t fill = uint32_t(o_.fill_below);
  const bool by_world = o_.fill_in != FillRule::Sensor, by_sensor = o_.fill_in != FillRule::World;
  const grid::CellIndexer bin(grid_);
  const float range2 = o_.use_range_m * o_.use_range_m;  // inf stays inf
  for (size_t s = 0; s < key_.size(); ++s) {
    if (!count_[s] || (by_world && cur_[s] >= fill)) continue;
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
      const io::Point q = io::apply(world_to_sensor, p[k]);
      // Carved only inside the grid, where it could be used: a point beyond it is tested in
      // every frame that has it inside, before it is used.
      const bool inside = std::abs(q.x) < half && std::abs(q.y) < half;
      if (o_.carve && inside && p[k].z > lowest + o_.ground_keep_m && seen_through(q)) {
        ++stats_.carved;
        continue;
      }
      p[kept] = p[k], born[kept] = born[k], ++kept;
      if (!inside || q.x * q.x + q.y * q.y > range2) continue;
      if (by_sensor) {
        const int64_t c = bin.index(q.x, q.y);
        if (c < 0 || own_[size_t(c)] >= fill) continue;
      }
      out_.push_back(q);
    }
    count_[s] = uint8_t(kept);
  }
}

// The current points go in front of each cell's list (at most points_per_cell of them, evenly
// spaced through the cell's returns); the freshest stored points fill what is left.
void TemporalFusion::store_current(std::span<const io::Point> world) {
  start_[0] = 0;
  for (size_t s = 0; s < cur_.size(); ++s) start_[s + 1] = start_[s] + cur_[s];
  if (order_.size() < start_.back()) order_.resize(start_.back());  // grows only, as world_
  std::vector<uint32_t>& fill = cur_;  // reused as the running position per slot
  for (size_t s = 0; s < cur_.size(); ++s) fill[s] = start_[s];
  for (size_t i = 0; i < world.size(); ++i)  // the slots count_current found
    if (slot_[i] != kNoSlot) order_[fill[slot_[i]]++] = uint32_t(i);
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
      for (int k = 0; o_.mix_frames && k < count_[s] && c < k_; ++k)
        keep_p[c] = p[k], keep_b[c++] = born[k];
      std::copy(keep_p, keep_p + c, p);
      std::copy(keep_b, keep_b + c, born);
      count_[s] = uint8_t(c);
    }
    stats_.stored += count_[s];
  }
}

}  // namespace vkt::temporal
