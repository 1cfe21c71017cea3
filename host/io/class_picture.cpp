// SPDX-License-Identifier: Apache-2.0
#include "host/io/class_picture.h"

#include <algorithm>
#include <stdexcept>

#include "host/io/bitmap_font.h"
#include "host/io/class_palette.h"

namespace vkt::io {
namespace {

constexpr int kMargin = 10, kTextScale = 2, kGap = 6, kSwatch = 14, kEntryGap = 20;
constexpr int kTextHeight = kGlyphHeight * kTextScale;
constexpr std::array<uint8_t, 3> kInk{0, 0, 0}, kFrame{160, 160, 160};

void check(const ClassGrid& g) {
  if (g.rows <= 0 || g.cols <= 0 || g.labels.size() != size_t(g.rows) * size_t(g.cols)) {
    throw std::invalid_argument("label grid of " + std::to_string(g.labels.size()) +
                                " cells is not " + std::to_string(g.rows) + " x " +
                                std::to_string(g.cols));
  }
  for (uint8_t l : g.labels) {
    if (l >= kClassColours.size())
      throw std::invalid_argument("class id " + std::to_string(l) + " is not 0..3");
  }
}

void draw_grid(RgbImage& img, int x0, int y0, const ClassGrid& g, int scale) {
  // A one-pixel frame, so that the black unknown cells at the edge do not run into the page.
  fill_rect(img, x0 - 1, y0 - 1, g.cols * scale + 2, g.rows * scale + 2, kFrame);
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      fill_rect(img, x0 + c * scale, y0 + r * scale, scale, scale,
                kClassColours[g.labels[size_t(r) * size_t(g.cols) + size_t(c)]]);
    }
  }
}

int legend_entry_width(size_t k) { return kSwatch + kGap + text_width(kClassNames[k], kTextScale); }

// Legend entries flow left to right and wrap at `width`; returns the rows it takes.
int legend_rows(int width) {
  int rows = 1, x = 0;
  for (size_t k = 0; k < kClassNames.size(); ++k) {
    int w = legend_entry_width(k);
    if (x > 0 && x + w > width) ++rows, x = 0;
    x += w + kEntryGap;
  }
  return rows;
}

void draw_legend(RgbImage& img, int x0, int y0, int width) {
  int x = 0, y = y0;
  for (size_t k = 0; k < kClassNames.size(); ++k) {
    int w = legend_entry_width(k);
    if (x > 0 && x + w > width) x = 0, y += kTextHeight + kGap;
    fill_rect(img, x0 + x, y, kSwatch, kSwatch, kFrame);
    fill_rect(img, x0 + x + 1, y + 1, kSwatch - 2, kSwatch - 2, kClassColours[k]);
    draw_text(img, x0 + x + kSwatch + kGap, y, kClassNames[k], kTextScale, kInk);
    x += w + kEntryGap;
  }
}

}  // namespace

int picture_scale(int rows, int cols) {
  int side = std::max(rows, cols);
  return side <= 0 ? 1 : std::clamp(800 / side, 1, 4);
}

RgbImage draw_class_picture(std::span<const ClassGrid> grids) {
  if (grids.empty()) throw std::invalid_argument("no label grid to draw");
  int scale = 4, grids_width = 0, grid_height = 0;
  bool titled = false;
  for (const ClassGrid& g : grids) {
    check(g);
    scale = std::min(scale, picture_scale(g.rows, g.cols));
    titled = titled || !g.title.empty();
  }
  for (const ClassGrid& g : grids) {
    int w = std::max(g.cols * scale, text_width(g.title, kTextScale));
    grids_width += w + (grids_width ? kMargin : 0);
    grid_height = std::max(grid_height, g.rows * scale);
  }
  int widest_entry = 0;
  for (size_t k = 0; k < kClassNames.size(); ++k)
    widest_entry = std::max(widest_entry, legend_entry_width(k));
  int content_width = std::max(grids_width, widest_entry);
  int rows = legend_rows(content_width);
  int title_height = titled ? kTextHeight + kGap : 0;
  int legend_height = rows * kTextHeight + (rows - 1) * kGap;

  RgbImage img;
  img.width = content_width + 2 * kMargin;
  img.height = kMargin + title_height + grid_height + kMargin + legend_height + kMargin;
  img.rgb.assign(size_t(img.width) * size_t(img.height) * 3, 255);
  int x = kMargin;
  for (const ClassGrid& g : grids) {
    draw_text(img, x, kMargin, g.title, kTextScale, kInk);
    draw_grid(img, x, kMargin + title_height, g, scale);
    x += std::max(g.cols * scale, text_width(g.title, kTextScale)) + kMargin;
  }
  draw_legend(img, kMargin, kMargin + title_height + grid_height + kMargin, content_width);
  return img;
}

void write_class_picture(const std::string& path, std::span<const ClassGrid> grids) {
  RgbImage img;
  try {
    img = draw_class_picture(grids);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  write_png(path, img);
}

}  // namespace vkt::io
