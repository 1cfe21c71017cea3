// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "host/io/class_picture.h"
#include "host/io/image.h"
#include "host/io/npy.h"

namespace vkt::mrf {

CellLayers cell_layers(std::span<const io::Point> points, std::span<const float> ground_height,
                       const grid::GridSpec& grid, std::span<const float> posterior) {
  CellLayers l;
  cell_layers_into(points, ground_height, grid, posterior, l);
  return l;
}

void cell_layers_into(std::span<const io::Point> points, std::span<const float> ground_height,
                      const grid::GridSpec& grid, std::span<const float> posterior, CellLayers& l) {
  const size_t cells = size_t(grid.cells_per_side()) * size_t(grid.cells_per_side());
  if (ground_height.size() != cells)
    throw std::invalid_argument("cell layers: " + std::to_string(ground_height.size()) +
                                " ground heights for " + std::to_string(cells) + " cells");
  if (!posterior.empty() && posterior.size() != cells * 3)
    throw std::invalid_argument("cell layers: " + std::to_string(posterior.size()) +
                                " posterior values for " + std::to_string(cells) + " cells");
  // assign(): the vectors keep their storage from one call to the next (the node's case).
  l.ground_height.assign(ground_height.begin(), ground_height.end());
  l.max_height.assign(cells, NAN);
  l.point_count.assign(cells, 0);
  l.posterior.assign(posterior.begin(), posterior.end());
  const grid::CellIndexer cells_of(grid);
  for (const io::Point& p : points) {
    const int64_t c = cells_of.index(p.x, p.y);
    if (c < 0 || !(std::abs(p.z) < 2048.0f)) continue;
    float& m = l.max_height[size_t(c)];
    m = l.point_count[size_t(c)]++ ? std::max(m, p.z) : p.z;
  }
}

namespace {
// The layer files and map.yaml's `layers:` block naming them.
void write_layers(const std::string& dir, const CellLayers& l, size_t n, std::ostream& yaml,
                  OutputPaths& p) {
  const std::vector<size_t> shape{n, n};
  if (l.ground_height.size() != n * n || l.max_height.size() != n * n ||
      l.point_count.size() != n * n || (!l.posterior.empty() && l.posterior.size() != n * n * 3))
    throw std::runtime_error(dir + ": cell layers of another grid size");
  p.layers = {dir + "/ground_height.npy", dir + "/max_height.npy", dir + "/point_count.npy"};
  io::write_npy<float>(p.layers[0], l.ground_height, shape);
  io::write_npy<float>(p.layers[1], l.max_height, shape);
  io::write_npy<int32_t>(p.layers[2], l.point_count, shape);
  yaml << "layers:  # (rows, cols) as labels.npy: row 0 ahead (largest x), col 0 left\n"
          "  ground_height: ground_height.npy  # float32 m, NaN: no ground cell near\n"
          "  max_height: max_height.npy  # float32 m, NaN: empty cell\n"
          "  point_count: point_count.npy  # int32\n";
  if (l.posterior.empty()) return;
  p.layers.push_back(dir + "/posterior.npy");
  io::write_npy<float>(p.layers.back(), l.posterior, {n, n, 3});
  yaml << "  posterior: posterior.npy  # float32 (rows, cols, 3): road, rough, obstacle "
          "fractions of the posterior sweeps, NaN: unknown\n";
}
}  // namespace

OutputPaths write_label_outputs(const std::string& dir, std::span<const uint8_t> labels, int rows,
                                int cols, float cell_m, const CellLayers* layers) {
  if (rows <= 0 || rows != cols || labels.size() != size_t(rows) * size_t(cols)) {
    throw std::runtime_error(dir + ": a square label grid is needed, got " +
                             std::to_string(labels.size()) + " cells for " + std::to_string(rows) +
                             " x " + std::to_string(cols));
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the directory: " + ec.message());
  OutputPaths p{dir + "/labels.npy", dir + "/labels.png", dir + "/map.pgm", dir + "/map.yaml"};
  io::write_npy<uint8_t>(p.npy, labels, {size_t(rows), size_t(cols)});
  io::ClassGrid grid{labels, rows, cols, "labels"};
  io::write_class_picture(p.png, std::span<const io::ClassGrid>(&grid, 1));

  io::GrayImage map;
  map.width = cols;
  map.height = rows;
  map.pixels.resize(labels.size());
  const int n = rows;
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) {
      uint8_t l = labels[size_t(n - 1 - c) * n + size_t(r)];
      map.pixels[size_t(r) * n + c] = l == 2 ? 0 : (l == 3 ? 205 : 254);
    }
  }
  io::write_pgm(p.pgm, map);
  std::ostringstream yaml;
  float half = float(n) * cell_m * 0.5f;
  yaml << "image: map.pgm\nresolution: " << cell_m << "\norigin: [" << -half << ", " << -half
       << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (layers) write_layers(dir, *layers, size_t(n), yaml, p);
  const std::string text = yaml.str();
  io::write_file_bytes(p.yaml,
                       std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  return p;
}

}  // namespace vkt::mrf
