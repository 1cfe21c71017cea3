// SPDX-License-Identifier: Apache-2.0
#include "host/io/class_picture.h"

#include <gtest/gtest.h>

#include <array>
#include <stdexcept>
#include <vector>

#include "host/io/bitmap_font.h"
#include "host/io/class_palette.h"

namespace vkt::io {
namespace {

std::array<uint8_t, 3> pixel(const RgbImage& img, int x, int y) {
  const uint8_t* p = &img.rgb[(size_t(y) * size_t(img.width) + size_t(x)) * 3];
  return {p[0], p[1], p[2]};
}

size_t count_colour(const RgbImage& img, std::array<uint8_t, 3> c, int y0, int y1) {
  size_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = 0; x < img.width; ++x) n += pixel(img, x, y) == c;
  return n;
}

TEST(ClassPicture, ScaleIsFourPixelsUpTo200CellsThenShrinks) {
  EXPECT_EQ(picture_scale(200, 200), 4);
  EXPECT_EQ(picture_scale(10, 10), 4);
  EXPECT_EQ(picture_scale(400, 400), 2);
  EXPECT_EQ(picture_scale(800, 800), 1);
  EXPECT_EQ(picture_scale(4000, 4000), 1);
}

TEST(ClassPicture, CellsAreSquaresOfTheirClassColourWithALegendOfEveryClass) {
  const int rows = 200, cols = 200;
  std::vector<uint8_t> labels(size_t(rows) * cols, 3);
  labels[0] = 0;                        // top-left cell road
  labels[size_t(5) * cols + 7] = 2;     // row 5, col 7 obstacle
  labels[size_t(rows) * cols - 1] = 1;  // bottom-right rough
  ClassGrid g{labels, rows, cols, "labels"};
  RgbImage img = draw_class_picture(std::span<const ClassGrid>(&g, 1));
  const int s = picture_scale(rows, cols);
  ASSERT_GE(img.width, cols * s);
  ASSERT_GE(img.height, rows * s);
  // The grid's top-left corner: the first pixel of the road class colour, scanning rows.
  int gx = -1, gy = -1;
  for (int y = 0; y < img.height && gx < 0; ++y)
    for (int x = 0; x < img.width; ++x)
      if (pixel(img, x, y) == kClassColours[0]) {
        gx = x, gy = y;
        break;
      }
  ASSERT_GE(gx, 0);
  for (int dy = 0; dy < s; ++dy)
    for (int dx = 0; dx < s; ++dx) {
      EXPECT_EQ(pixel(img, gx + dx, gy + dy), kClassColours[0]);
      EXPECT_EQ(pixel(img, gx + 7 * s + dx, gy + 5 * s + dy), kClassColours[2]);
      EXPECT_EQ(pixel(img, gx + (cols - 1) * s + dx, gy + (rows - 1) * s + dy), kClassColours[1]);
    }
  EXPECT_EQ(pixel(img, gx + s, gy), kClassColours[3]);
  // Under the grid: a swatch of every class and ink for their names.
  const int below = gy + rows * s + 1;
  for (const auto& c : kClassColours) EXPECT_GT(count_colour(img, c, below, img.height), 100u);
  // Above the grid: the title, in black ink on white.
  EXPECT_GT(count_colour(img, {0, 0, 0}, 0, gy - 1), 20u);
}

TEST(ClassPicture, SideBySideGridsShareOneLegend) {
  std::vector<uint8_t> a(12 * 10, 0), b(12 * 10, 2);
  std::array<ClassGrid, 2> grids{ClassGrid{a, 12, 10, "truth"}, ClassGrid{b, 12, 10, "labels"}};
  RgbImage one = draw_class_picture(std::span<const ClassGrid>(grids.data(), 1));
  RgbImage two = draw_class_picture(grids);
  EXPECT_GT(two.width, one.width);
  EXPECT_EQ(two.height, one.height);
  const int s = picture_scale(12, 10);
  // Each grid's cells, plus the legend's swatch (12 x 12 inside its frame).
  EXPECT_EQ(count_colour(two, kClassColours[2], 0, two.height), size_t(12 * 10 * s * s + 144));
}

TEST(ClassPicture, TextIsDrawnFromTheFontAndMeasured) {
  EXPECT_EQ(text_width("road", 2), 4 * 12 - 2);
  EXPECT_EQ(text_width("", 2), 0);
  RgbImage img{40, 20, std::vector<uint8_t>(40 * 20 * 3, 255)};
  draw_text(img, 1, 1, "l", 1,
            {0, 0, 0});  // 'l': 5 rows of one pixel, a 2-pixel top, a 3-pixel foot
  EXPECT_EQ(count_colour(img, {0, 0, 0}, 0, 20), 2u + 5 + 3);
  draw_text(img, 30, 15, "wide text clipped at the edge", 2, {0, 0, 0});  // must not crash
}

TEST(ClassPicture, BadGridsAreRefused) {
  std::vector<uint8_t> labels(6, 0);
  ClassGrid wrong_size{labels, 2, 4, ""};
  EXPECT_THROW(draw_class_picture(std::span<const ClassGrid>(&wrong_size, 1)),
               std::invalid_argument);
  labels[3] = 7;
  ClassGrid bad_id{labels, 2, 3, ""};
  EXPECT_THROW(draw_class_picture(std::span<const ClassGrid>(&bad_id, 1)), std::invalid_argument);
  EXPECT_THROW(draw_class_picture({}), std::invalid_argument);
  try {
    write_class_picture("/tmp/x.png", std::span<const ClassGrid>(&bad_id, 1));
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp/x.png: class id 7"), std::string::npos);
  }
}

}  // namespace
}  // namespace vkt::io
