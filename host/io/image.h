// SPDX-License-Identifier: Apache-2.0
// Grey and colour images in and out: PNG (libpng) and PGM (Netpbm P2 ascii / P5 binary).
// Pixels are row-major, row 0 at the top of the picture (the file's first row).
// read_gray_image: PNG of any colour type and bit depth is converted to 8-bit luminance by
// libpng's simplified API (RGB -> Y with its sRGB coefficients; alpha composited onto black);
// PGM with maxval <= 65535 (8 or 16 bit) is rescaled to 0..255 as round(v * 255 / maxval).
// Faults throw std::runtime_error "<path>: <what is wrong>".
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vkt::io {

struct GrayImage {
  int width = 0, height = 0;
  std::vector<uint8_t> pixels;  // row-major, width * height
};

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, width * height * 3 (r, g, b)
};

// Paints the w x h rectangle with its top-left corner at (x0, y0); the part outside the image is
// clipped (the pictures' one drawing primitive: cells, frames, swatches, font pixels).
void fill_rect(RgbImage& image, int x0, int y0, int w, int h, std::array<uint8_t, 3> colour);

// By content (PNG signature, or "P2"/"P5"), not by extension.
GrayImage read_gray_image(const std::string& path);
// The same from bytes in memory (`name` names it in errors; the fuzzers use this).
GrayImage parse_gray_image(std::span<const uint8_t> file, const std::string& name);

void write_png(const std::string& path, const GrayImage& image);
void write_png(const std::string& path, const RgbImage& image);
void write_pgm(const std::string& path, const GrayImage& image);  // P5, maxval 255

}  // namespace vkt::io
