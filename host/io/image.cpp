// SPDX-License-Identifier: Apache-2.0
#include "host/io/image.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "host/io/npy.h"  // read_file_bytes, write_file_bytes

namespace vkt::io {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

constexpr long kMaxPixels = 1L << 28;  // refuse absurd sizes rather than allocate gigabytes

GrayImage parse_png(std::span<const uint8_t> f, const std::string& name) {
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, f.data(), f.size())) {
    std::string msg = img.message;
    png_image_free(&img);
    fail(name, "bad PNG (" + msg + ")");
  }
  if (img.width == 0 || img.height == 0 || long(img.width) * long(img.height) > kMaxPixels) {
    png_image_free(&img);
    fail(name,
         "unsupported PNG size " + std::to_string(img.width) + " x " + std::to_string(img.height));
  }
  img.format = PNG_FORMAT_GRAY;
  GrayImage out;
  out.width = int(img.width);
  out.height = int(img.height);
  out.pixels.resize(size_t(out.width) * size_t(out.height));
  if (!png_image_finish_read(&img, nullptr, out.pixels.data(), 0, nullptr)) {
    std::string msg = img.message;
    png_image_free(&img);
    fail(name, "bad or truncated PNG (" + msg + ")");
  }
  return out;
}

// Netpbm header tokens: whitespace separated, '#' starts a comment up to the end of the line.
class PgmReader {
 public:
  PgmReader(std::span<const uint8_t> f, const std::string& name) : f_(f), name_(name) {}
  long number(const char* what) {
    skip_space_and_comments();
    if (pos_ >= f_.size() || f_[pos_] < '0' || f_[pos_] > '9') {
      fail(name_,
           std::string("bad PGM: expected ") + what + (pos_ >= f_.size() ? " (truncated)" : ""));
    }
    long v = 0;
    while (pos_ < f_.size() && f_[pos_] >= '0' && f_[pos_] <= '9') {
      v = v * 10 + (f_[pos_++] - '0');
      if (v > (1L << 30)) fail(name_, std::string("bad PGM: ") + what + " too large");
    }
    return v;
  }
  void single_space() {  // P5: exactly one whitespace byte between maxval and the raster
    if (pos_ >= f_.size()) fail(name_, "bad PGM: truncated before the raster");
    ++pos_;
  }
  size_t pos() const { return pos_; }

 private:
  void skip_space_and_comments() {
    while (pos_ < f_.size()) {
      uint8_t c = f_[pos_];
      if (c == '#') {
        while (pos_ < f_.size() && f_[pos_] != '\n') ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
        ++pos_;
      } else {
        break;
      }
    }
  }
  std::span<const uint8_t> f_;
  const std::string& name_;
  size_t pos_ = 2;
};

GrayImage parse_pgm(std::span<const uint8_t> f, const std::string& name) {
  bool binary = f[1] == '5';
  PgmReader r(f, name);
  long w = r.number("width"), h = r.number("height"), maxval = r.number("maxval");
  if (w <= 0 || h <= 0 || w * h > kMaxPixels) {
    fail(name, "bad PGM: unsupported size " + std::to_string(w) + " x " + std::to_string(h));
  }
  if (maxval <= 0 || maxval > 65535)
    fail(name, "bad PGM: maxval " + std::to_string(maxval) + " not in 1..65535");
  GrayImage out;
  out.width = int(w);
  out.height = int(h);
  size_t n = size_t(w) * size_t(h);
  out.pixels.resize(n);
  auto scale = [&](long v) -> uint8_t {
    if (v > maxval)
      fail(name,
           "bad PGM: sample " + std::to_string(v) + " above maxval " + std::to_string(maxval));
    return uint8_t(std::lround(double(v) * 255.0 / double(maxval)));
  };
  if (binary) {
    r.single_space();
    size_t bytes_per = maxval > 255 ? 2 : 1;
    size_t start = r.pos();
    if (f.size() - start < n * bytes_per) {
      fail(name, "truncated PGM raster: needs " + std::to_string(n * bytes_per) + " bytes, has " +
                     std::to_string(f.size() - start));
    }
    for (size_t i = 0; i < n; ++i) {
      long v = bytes_per == 2 ? (long(f[start + 2 * i]) << 8 | f[start + 2 * i + 1]) : f[start + i];
      out.pixels[i] = scale(v);
    }
  } else {
    for (size_t i = 0; i < n; ++i) out.pixels[i] = scale(r.number("a sample"));
  }
  return out;
}

}  // namespace

GrayImage parse_gray_image(std::span<const uint8_t> f, const std::string& name) {
  static const uint8_t png_sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (f.size() >= 8 && std::memcmp(f.data(), png_sig, 8) == 0) return parse_png(f, name);
  if (f.size() >= 2 && f[0] == 'P' && (f[1] == '2' || f[1] == '5')) return parse_pgm(f, name);
  if (f.empty()) fail(name, "empty file");
  fail(name, "not a PNG or PGM (P2/P5) image");
}

GrayImage read_gray_image(const std::string& path) {
  return parse_gray_image(read_file_bytes(path), path);
}

namespace {
void write_png_pixels(const std::string& path, int width, int height, uint32_t format,
                      const uint8_t* data, size_t expected, size_t have) {
  if (width <= 0 || height <= 0) fail(path, "cannot write an empty image");
  if (have != expected) fail(path, "image buffer size does not match width x height");
  png_image img;
  std::memset(&img, 0, sizeof img);
  img.version = PNG_IMAGE_VERSION;
  img.width = uint32_t(width);
  img.height = uint32_t(height);
  img.format = format;
  if (!png_image_write_to_file(&img, path.c_str(), 0, data, 0, nullptr)) {
    std::string msg = img.message;  // libpng has removed the file it could not finish
    png_image_free(&img);
    throw WriteError(path + ": cannot write PNG (" + msg + ")");
  }
}
}  // namespace

void write_png(const std::string& path, const GrayImage& image) {
  write_png_pixels(path, image.width, image.height, PNG_FORMAT_GRAY, image.pixels.data(),
                   size_t(std::max(image.width, 0)) * size_t(std::max(image.height, 0)),
                   image.pixels.size());
}

void fill_rect(RgbImage& image, int x0, int y0, int w, int h, std::array<uint8_t, 3> colour) {
  const int x1 = std::min(x0 + w, image.width), y1 = std::min(y0 + h, image.height);
  for (int y = std::max(y0, 0); y < y1; ++y) {
    for (int x = std::max(x0, 0); x < x1; ++x) {
      std::copy(colour.begin(), colour.end(),
                &image.rgb[(size_t(y) * size_t(image.width) + size_t(x)) * 3]);
    }
  }
}

void write_png(const std::string& path, const RgbImage& image) {
  write_png_pixels(path, image.width, image.height, PNG_FORMAT_RGB, image.rgb.data(),
                   size_t(std::max(image.width, 0)) * size_t(std::max(image.height, 0)) * 3,
                   image.rgb.size());
}

void write_pgm(const std::string& path, const GrayImage& image) {
  if (image.width <= 0 || image.height <= 0) fail(path, "cannot write an empty image");
  if (image.pixels.size() != size_t(image.width) * size_t(image.height)) {
    fail(path, "image buffer size does not match width x height");
  }
  std::string header =
      "P5\n" + std::to_string(image.width) + " " + std::to_string(image.height) + "\n255\n";
  std::vector<uint8_t> out(header.begin(), header.end());
  out.insert(out.end(), image.pixels.begin(), image.pixels.end());
  write_file_bytes(path, out);
}

}  // namespace vkt::io
