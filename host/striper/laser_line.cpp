// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   laser_line_extract  the line's row per image column, triangulated onto the laser plane
#include "host/striper/laser_line.h"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

namespace vkt::striper {
namespace {

void check_sizes(size_t pixels, int width, int height, int images, size_t out) {
  if (width < 1 || height < 1 || images < 0)
    throw std::invalid_argument("laser line: bad image size " + std::to_string(width) + " x " +
                                std::to_string(height));
  if (pixels != size_t(width) * height * images)
    throw std::invalid_argument("laser line: " + std::to_string(pixels) + " pixels for " +
                                std::to_string(images) + " images of " + std::to_string(width) +
                                " x " + std::to_string(height));
  if (out != size_t(width) * images)
    throw std::invalid_argument("laser line: output holds the wrong number of points");
}

std::array<float, 12> homography_floats(const Calibration& c) {
  std::array<float, 12> h{};
  for (int i = 0; i < 9; ++i) h[i] = float(c.h[i]);
  return h;
}

}  // namespace

void extract_line_cpu(const Calibration& calibration, std::span<const uint8_t> pixels, int width,
                      int height, int images, const LineParams& params, std::span<LinePoint> out) {
  check_sizes(pixels.size(), width, height, images, out.size());
  const auto h = homography_floats(calibration);
  const uint32_t H = uint32_t(height), W = uint32_t(width);
  for (uint32_t img = 0; img < uint32_t(images); ++img) {
    for (uint32_t col = 0; col < W; ++col) {
      const uint8_t* base = pixels.data() + size_t(img) * H * W + col;
      uint32_t peak = 0, first = 0, last = 0, sum = 0;
      for (uint32_t r = 0; r < H; ++r) {
        uint32_t p = base[size_t(r) * W];
        sum += p;
        if (p > peak) {
          peak = p;
          first = last = r;
        } else if (p == peak && last + 1 == r) {
          last = r;
        }
      }
      uint32_t mean = sum / H;
      LinePoint& o = out[size_t(img) * W + col];
      o = {-1.0f, 0.0f, 0.0f, 0.0f};
      if (peak < mean + params.min_contrast) continue;
      uint32_t centre = (first + last) / 2, t = (peak + mean) / 2;
      uint32_t r0 = centre >= params.half_window ? centre - params.half_window : 0;
      uint32_t r1 = std::min(centre + params.half_window, H - 1);
      int32_t weight = 0, moment = 0;
      for (uint32_t r = r0; r <= r1; ++r) {
        uint32_t p = base[size_t(r) * W];
        if (p > t) {
          int32_t w = int32_t(p - t);
          weight += w;
          moment += (int32_t(r) - int32_t(centre)) * w;
        }
      }
      if (weight == 0) continue;
      float row = float(centre) + float(moment) / float(weight);
      float u = float(col);
      float X = h[0] * u + h[1] * row + h[2];
      float Y = h[3] * u + h[4] * row + h[5];
      float Wh = h[6] * u + h[7] * row + h[8];
      o = {row, X / Wh, Y / Wh, float(peak - mean)};
    }
  }
}

LineExtractor::LineExtractor(Context& ctx, const Calibration& calibration, int width, int height,
                             int max_images, LineParams params)
    : ctx_(ctx),
      calibration_(calibration),
      width_(width),
      height_(height),
      max_images_(std::max(1, max_images)),
      params_(params),
      kernel_(ctx, "laser_line_extract", {64, 1, 1}),
      pixels_(ctx, (size_t(width) * height * max_images_ + 3) / 4),
      points_(ctx, size_t(width) * max_images_),
      list_(ctx) {}

void LineExtractor::run(std::span<const uint8_t> pixels, int images, std::span<LinePoint> out,
                        Profiler* profiler) {
  check_sizes(pixels.size(), width_, height_, images, out.size());
  if (images > max_images_)
    throw std::invalid_argument("laser line: more images than the extractor was made for");
  if (images == 0) return;
  pixels_.write_bytes(pixels.data(), pixels.size());
  if (recorded_images_ != images) {  // record once per batch size, resubmit afterwards
    LineExtractPush push{uint32_t(width_),
                         uint32_t(height_),
                         uint32_t(images),
                         params_.half_window,
                         params_.min_contrast,
                         {0, 0, 0},
                         {}};
    auto h = homography_floats(calibration_);
    std::copy(h.begin(), h.end(), push.h);
    list_.begin();
    list_.begin_region("laser_line_extract");
    list_.dispatch(kernel_, {&pixels_, &points_}, push, {uint32_t(width_), uint32_t(images), 1});
    list_.end_region();
    list_.end();
    recorded_images_ = images;
  }
  list_.run(profiler);
  points_.download(out);
}

}  // namespace vkt::striper
