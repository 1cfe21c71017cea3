// SPDX-License-Identifier: Apache-2.0
#include "host/temporal/drive_map.h"

#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "host/io/class_picture.h"
#include "host/io/image.h"
#include "host/io/npy.h"

namespace vkt::temporal {
namespace {

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
int64_t tile_key(int64_t ti, int64_t tj) { return (ti << 32) ^ (tj & 0xffffffff); }

}  // namespace

DriveMap::DriveMap(const grid::GridSpec& grid, int max_cells_per_side, bool layers)
    : grid_(grid), max_side_(max_cells_per_side), layers_(layers) {}

void DriveMap::add(std::span<const uint8_t> labels, int rows, int cols,
                   const io::Pose& sensor_to_world, const mrf::CellLayers* layers) {
  if (layers_ && !layers) throw std::logic_error("DriveMap: a map with layers needs each frame's");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const double inv = 1.0 / double(grid_.cell_m);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const uint8_t l = labels[size_t(r) * size_t(cols) + size_t(c)];
      if (l > 2) continue;
      const float cx = grid_.cell_center_x(r), cy = grid_.cell_center_y(c);
      const io::Point w = io::apply(sensor_to_world, {cx, cy, 0, 0});
      const int64_t i = int64_t(std::floor(w.x * inv)), j = int64_t(std::floor(w.y * inv));
      const int64_t ti = floor_div(i, kTile), tj = floor_div(j, kTile);
      Tile& tile = tiles_[tile_key(ti, tj)];
      const size_t cells = size_t(kTile) * kTile;
      if (tile.label.empty()) {
        tile.label.assign(cells, 3);
        if (layers_) tile.ground.assign(cells, nan), tile.top.assign(cells, nan);
        if (layers_) tile.count.assign(cells, 0);
      }
      const size_t at = size_t((i - ti * kTile) * kTile + (j - tj * kTile));
      tile.label[at] = l;
      if (layers_) {  // a height moves with the pose's z row at the cell's centre
        const size_t k = size_t(r) * size_t(cols) + size_t(c);
        auto world_z = [&](float z) {
          return std::isfinite(z) ? io::apply(sensor_to_world, {cx, cy, z, 0}).z : nan;
        };
        tile.ground[at] = world_z(layers->ground_height[k]);
        tile.top[at] = world_z(layers->max_height[k]);
        tile.count[at] = layers->point_count[k];
      }
      lo_i_ = std::min(lo_i_, i), hi_i_ = std::max(hi_i_, i);
      lo_j_ = std::min(lo_j_, j), hi_j_ = std::max(hi_j_, j);
    }
}

size_t DriveMap::cells() const {
  size_t n = 0;
  for (const auto& [key, tile] : tiles_)
    for (uint8_t l : tile.label) n += l <= 2;
  return n;
}

void DriveMap::write(const std::string& dir) const {
  if (tiles_.empty()) throw std::runtime_error(dir + ": the drive map is empty (no cell labelled)");
  const int64_t w = hi_i_ - lo_i_ + 1, h = hi_j_ - lo_j_ + 1;  // x across, y up
  if (w > max_side_ || h > max_side_)
    throw std::runtime_error(dir + ": the drive map would be " + std::to_string(w) + " x " +
                             std::to_string(h) + " cells, more than " + std::to_string(max_side_) +
                             " a side");
  const size_t n = size_t(w * h);
  std::vector<uint8_t> labels(n, 3);
  std::vector<float> ground(layers_ ? n : 0, std::numeric_limits<float>::quiet_NaN());
  std::vector<float> top = ground;
  std::vector<int32_t> count(layers_ ? n : 0, 0);
  for (const auto& [key, tile] : tiles_) {
    const int64_t ti = key >> 32, tj = int64_t(int32_t(uint32_t(key & 0xffffffff)));
    for (int a = 0; a < kTile; ++a)
      for (int b = 0; b < kTile; ++b) {
        const size_t from = size_t(a * kTile + b);
        if (tile.label[from] > 2) continue;
        const int64_t i = ti * kTile + a, j = tj * kTile + b;
        const size_t to = size_t((hi_j_ - j) * w + (i - lo_i_));  // row 0: the largest y
        labels[to] = tile.label[from];
        if (layers_) ground[to] = tile.ground[from], top[to] = tile.top[from];
        if (layers_) count[to] = tile.count[from];
      }
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the directory: " + ec.message());
  io::write_npy<uint8_t>(dir + "/labels.npy", labels, {size_t(h), size_t(w)});
  if (layers_) {
    io::write_npy<float>(dir + "/ground_height.npy", ground, {size_t(h), size_t(w)});
    io::write_npy<float>(dir + "/max_height.npy", top, {size_t(h), size_t(w)});
    io::write_npy<int32_t>(dir + "/point_count.npy", count, {size_t(h), size_t(w)});
  }
  io::ClassGrid grid{labels, int(h), int(w), "drive map"};
  io::write_class_picture(dir + "/labels.png", std::span<const io::ClassGrid>(&grid, 1));
  io::GrayImage map{int(w), int(h), std::vector<uint8_t>(labels.size())};
  for (size_t k = 0; k < labels.size(); ++k)
    map.pixels[k] = labels[k] == 2 ? 0 : (labels[k] == 3 ? 205 : 254);
  io::write_pgm(dir + "/map.pgm", map);
  std::ostringstream yaml;
  yaml << "image: map.pgm\nresolution: " << grid_.cell_m << "\norigin: ["
       << double(lo_i_) * grid_.cell_m << ", " << double(lo_j_) * grid_.cell_m
       << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  const std::string text = yaml.str();
  io::write_file_bytes(dir + "/map.yaml",
                       std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
}

}  // namespace vkt::temporal
