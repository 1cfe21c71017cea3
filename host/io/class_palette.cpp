#include "host/io/class_palette.h"

#include <stdexcept>

#include "host/io/image.h"

namespace vkt::io {

void write_class_png(const std::string& path, std::span<const uint8_t> labels, int rows, int cols) {
  if (rows <= 0 || cols <= 0 || labels.size() != size_t(rows) * size_t(cols)) {
    throw std::runtime_error(path + ": label grid of " + std::to_string(labels.size()) +
                             " cells is not " + std::to_string(rows) + " x " +
                             std::to_string(cols));
  }
  RgbImage img{cols, rows, {}};
  img.rgb.reserve(labels.size() * 3);
  for (uint8_t l : labels) {
    if (l >= kClassColours.size())
      throw std::runtime_error(path + ": class id " + std::to_string(l) + " is not 0..3");
    img.rgb.insert(img.rgb.end(), kClassColours[l].begin(), kClassColours[l].end());
  }
  write_png(path, img);
}

}  // namespace vkt::io
