// SPDX-License-Identifier: Apache-2.0
// A 5 x 7 pixel bitmap font for the few words our pictures carry (titles, legends): lower-case
// letters, digits, space and . , : % - / ( ). Upper case is drawn as lower case; any other
// character as a blank. Here because no font library is needed for a legend of four words.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

#include "host/io/image.h"

namespace vkt::io {

inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// Pixels of the text at `scale` (each font pixel a scale x scale square), glyphs one font
// pixel apart: width = n * 6 * scale - scale.
int text_width(std::string_view text, int scale);

// Draws `text` with its top-left corner at (x, y); pixels outside the image are clipped.
void draw_text(RgbImage& image, int x, int y, std::string_view text, int scale,
               std::array<uint8_t, 3> colour);

}  // namespace vkt::io
