// SPDX-License-Identifier: Apache-2.0
// Label-grid pictures a person can read (labels.png, truth.png and the demo's compare.png):
// each cell a square of picture_scale() pixels, a title above each grid, grids side by side,
// and a legend of the classes (kClassColours with kClassNames) under them, on white.
// Orientation as the grid's (host/grid/README.md): row 0 at the top.
#pragma once
#include <cstdint>
#include <span>
#include <string>

#include "host/io/image.h"

namespace vkt::io {

struct ClassGrid {
  std::span<const uint8_t> labels;  // row-major class ids 0..3
  int rows = 0, cols = 0;
  std::string title;  // drawn above the grid; may be empty
};

// Pixels per cell: 4 up to 200 cells a side, then fewer, so that a picture stays near 800
// pixels wide; at least 1.
int picture_scale(int rows, int cols);

// Throws std::invalid_argument on a grid whose size differs from rows x cols or a class id
// above 3.
RgbImage draw_class_picture(std::span<const ClassGrid> grids);

// The same as a PNG; throws std::runtime_error "<path>: ..." on bad grids or I/O failure.
void write_class_picture(const std::string& path, std::span<const ClassGrid> grids);

}  // namespace vkt::io
