// The class palette: each class id's colour lands in the PNG; bad grids are refused.
#include "host/io/class_palette.h"

#include <gtest/gtest.h>

#include "host/io/image.h"
#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

TEST(ClassPalette, WritesEachClassInItsColour) {
  std::string dir = test::temp_dir("class_png");
  const std::vector<uint8_t> labels{0, 1, 2, 3, 3, 2};
  write_class_png(dir + "/c.png", labels, 2, 3);
  // Grey reading of an RGB PNG is libpng's luminance: the four colours give four distinct
  // values, the same value for the same class.
  GrayImage g = read_gray_image(dir + "/c.png");
  ASSERT_EQ(g.width, 3);
  ASSERT_EQ(g.height, 2);
  EXPECT_EQ(g.pixels[0], 128);  // road grey (128,128,128)
  EXPECT_EQ(g.pixels[3], 0);    // unknown black
  EXPECT_EQ(g.pixels[4], g.pixels[3]);
  EXPECT_EQ(g.pixels[5], g.pixels[2]);
  EXPECT_NE(g.pixels[1], g.pixels[2]);
}

TEST(ClassPalette, RefusesBadGrids) {
  std::string dir = test::temp_dir("class_png_bad");
  EXPECT_THROW(write_class_png(dir + "/bad.png", std::vector<uint8_t>{0, 1, 9, 2}, 2, 2),
               std::runtime_error);
  EXPECT_THROW(write_class_png(dir + "/bad.png", std::vector<uint8_t>{0, 1, 2}, 2, 2),
               std::runtime_error);
}

}  // namespace
}  // namespace vkt::io
