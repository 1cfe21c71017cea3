// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/point_picture.h"

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

#include "host/io/bitmap_font.h"
#include "host/io/class_palette.h"
#include "host/mrf/point_labels.h"

namespace vkt::mrf {
namespace {

constexpr std::array<uint8_t, 3> kOverheadColour{40, 90, 220};
constexpr std::array<uint8_t, 3> kBlack{0, 0, 0};

std::array<uint8_t, 3> colour_of(uint8_t label) {
  return label == kPointOverhead ? kOverheadColour : io::kClassColours[label];
}

void draw_legend(io::RgbImage& im, int top) {
  const char* names[] = {"road ground", "rough ground", "obstacle", "overhead"};
  int x = 10;
  for (uint8_t l = 0; l < 4; ++l) {
    io::fill_rect(im, x, top + 8, 20, 20, colour_of(l));
    io::draw_text(im, x + 28, top + 11, names[l], 2, kBlack);
    x += 28 + io::text_width(names[l], 2) + 24;
  }
}

}  // namespace

io::RgbImage point_label_picture(std::span<const io::Point> points, std::span<const uint8_t> labels,
                                 const grid::GridSpec& grid, int px_per_m) {
  if (points.size() != labels.size())
    throw std::invalid_argument("point picture: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(points.size()) + " points");
  if (px_per_m < 1 || px_per_m > 40)
    throw std::invalid_argument("point picture: " + std::to_string(px_per_m) +
                                " pixels a metre is not in 1..40");
  const float half = grid.half_extent();
  const int side = int(std::lround(2.0 * half * px_per_m)), legend = 36;
  io::RgbImage im{side, side + legend, {}};
  im.rgb.assign(size_t(im.width) * im.height * 3, 255);
  for (size_t i = 0; i < points.size(); ++i) {
    if (labels[i] > kPointOverhead) continue;
    // Row from x (forward up), column from y (left on the left): the grid's orientation.
    const int r = int(std::floor((half - points[i].x) * float(px_per_m)));
    const int c = int(std::floor((half - points[i].y) * float(px_per_m)));
    if (r < 0 || r >= side || c < 0 || c >= side) continue;
    const auto col = colour_of(labels[i]);
    std::copy(col.begin(), col.end(), im.rgb.begin() + (size_t(r) * im.width + c) * 3);
  }
  io::fill_rect(im, 0, side, side, 1, kBlack);
  draw_legend(im, side);
  return im;
}

}  // namespace vkt::mrf
