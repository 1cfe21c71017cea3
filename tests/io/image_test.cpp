// SPDX-License-Identifier: Apache-2.0
// PNG and PGM round trips, colour PNG to luminance, and malformed files.
#include "host/io/image.h"

#include <gtest/gtest.h>

#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::io {
namespace {

GrayImage random_gray(int w, int h, uint32_t seed) {
  GrayImage g{w, h, {}};
  for (auto v : test::random_uints(size_t(w) * h, seed, 255)) g.pixels.push_back(uint8_t(v));
  return g;
}

TEST(Image, PngAndPgmRoundTrip) {
  std::string dir = test::temp_dir("image_rt");
  GrayImage g = random_gray(37, 19, 5);
  write_png(dir + "/g.png", g);
  write_pgm(dir + "/g.pgm", g);
  for (const char* name : {"/g.png", "/g.pgm"}) {
    GrayImage back = read_gray_image(dir + name);
    EXPECT_EQ(back.width, 37);
    EXPECT_EQ(back.height, 19);
    EXPECT_EQ(back.pixels, g.pixels) << name;
  }
}

TEST(Image, RgbPngBecomesLuminance) {
  std::string dir = test::temp_dir("image_rgb");
  RgbImage c{2, 1, {255, 255, 255, 0, 0, 0}};
  write_png(dir + "/c.png", c);
  GrayImage g = read_gray_image(dir + "/c.png");
  ASSERT_EQ(g.pixels.size(), 2u);
  EXPECT_EQ(g.pixels[0], 255);
  EXPECT_EQ(g.pixels[1], 0);
  RgbImage grey{1, 1, {100, 100, 100}};
  write_png(dir + "/grey.png", grey);
  EXPECT_NEAR(read_gray_image(dir + "/grey.png").pixels[0], 100, 1);
}

TEST(Image, AsciiAnd16BitPgm) {
  std::string dir = test::temp_dir("image_pgm");
  std::string p2 = "P2\n# a comment\n3 2\n100\n0 50 100\n25 75 10\n";
  write_file_bytes(dir + "/a.pgm", std::vector<uint8_t>(p2.begin(), p2.end()));
  GrayImage a = read_gray_image(dir + "/a.pgm");
  EXPECT_EQ(a.pixels, (std::vector<uint8_t>{0, 128, 255, 64, 191, 26}));
  std::string p5 = "P5 2 1 65535\n";
  std::vector<uint8_t> b(p5.begin(), p5.end());
  b.insert(b.end(), {0xff, 0xff, 0x80, 0x00});
  write_file_bytes(dir + "/b.pgm", b);
  EXPECT_EQ(read_gray_image(dir + "/b.pgm").pixels, (std::vector<uint8_t>{255, 128}));
}

void expect_error(const std::string& path, const std::string& fragment) {
  try {
    read_gray_image(path);
    FAIL() << "no error for " << path;
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(Image, BadFilesGiveOneClearError) {
  std::string dir = test::temp_dir("image_bad");
  auto put = [&](const std::string& name, const std::string& s) {
    write_file_bytes(dir + "/" + name, std::vector<uint8_t>(s.begin(), s.end()));
    return dir + "/" + name;
  };
  expect_error(dir + "/missing.png", "cannot open");
  expect_error(put("empty.png", ""), "empty file");
  expect_error(put("text.png", "hello"), "not a PNG or PGM");
  expect_error(put("t.pgm", "P5 4 4 255\nabc"), "truncated PGM raster");
  expect_error(put("h.pgm", "P5 4"), "truncated");
  expect_error(put("m.pgm", "P2 1 1 0\n0"), "maxval");
  expect_error(put("s.pgm", "P2 1 1 10\n11"), "above maxval");
  GrayImage g = random_gray(16, 16, 9);
  write_png(dir + "/ok.png", g);
  auto bytes = read_file_bytes(dir + "/ok.png");
  bytes.resize(bytes.size() / 2);
  write_file_bytes(dir + "/cut.png", bytes);
  expect_error(dir + "/cut.png", "PNG");
}

TEST(Image, WriteRejectsInconsistentImages) {
  std::string dir = test::temp_dir("image_write");
  EXPECT_THROW(write_png(dir + "/e.png", GrayImage{}), std::runtime_error);
  EXPECT_THROW(write_pgm(dir + "/e.pgm", GrayImage{2, 2, {1, 2, 3}}), std::runtime_error);
}

TEST(Image, FillRectClipsToTheImage) {
  RgbImage img{5, 4, std::vector<uint8_t>(5 * 4 * 3, 0)};
  auto painted = [&] {
    std::string rows;
    for (int y = 0; y < img.height; ++y) {
      for (int x = 0; x < img.width; ++x) {
        const uint8_t* p = &img.rgb[(size_t(y) * 5 + size_t(x)) * 3];
        rows += p[0] == 0 ? '.' : p[0] == 9 && p[1] == 8 && p[2] == 7 ? '#' : '?';
      }
      rows += '/';
    }
    return rows;
  };
  fill_rect(img, 1, 1, 2, 2, {9, 8, 7});
  EXPECT_EQ(painted(), "...../.##../.##../...../");
  fill_rect(img, -2, -3, 3, 4, {9, 8, 7});  // over the top-left corner: (0, 0) alone
  fill_rect(img, 4, 3, 10, 10, {9, 8, 7});  // over the bottom-right corner: (4, 3) alone
  EXPECT_EQ(painted(), "#..../.##../.##../....#/");
  fill_rect(img, 5, 0, 2, 2, {1, 1, 1});   // right of the image
  fill_rect(img, 0, -5, 5, 5, {1, 1, 1});  // above it
  fill_rect(img, 0, 0, 0, 3, {1, 1, 1});   // empty
  fill_rect(img, 0, 0, 3, -1, {1, 1, 1});  // negative height
  EXPECT_EQ(painted(), "#..../.##../.##../....#/");
}

}  // namespace
}  // namespace vkt::io
