// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/outputs.h"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "host/io/class_picture.h"
#include "host/io/image.h"
#include "host/io/npy.h"

namespace vkt::mrf {

OutputPaths write_label_outputs(const std::string& dir, std::span<const uint8_t> labels, int rows,
                                int cols, float cell_m) {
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
  const std::string text = yaml.str();
  io::write_file_bytes(p.yaml,
                       std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()));
  return p;
}

}  // namespace vkt::mrf
