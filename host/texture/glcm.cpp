// SPDX-License-Identifier: Apache-2.0
#include "host/texture/glcm.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace vkt::texture {
namespace {

void check_levels(int levels) {
  if (levels < kMinLevels || levels > kMaxLevels) {
    throw std::invalid_argument("levels must be in [2, 256], got " + std::to_string(levels));
  }
}

void check_shape(size_t n, size_t count, int height, int width) {
  if (height <= 0 || width <= 0) throw std::invalid_argument("empty image (height or width is 0)");
  if (n != count * size_t(height) * size_t(width)) {
    throw std::invalid_argument("pixel count " + std::to_string(n) + " does not match " +
                                std::to_string(count) + " x " + std::to_string(height) + " x " +
                                std::to_string(width));
  }
}

template <class F>
LevelBatch quantize_real(std::span<const F> values, size_t count, int height, int width, int levels,
                         const std::string& what) {
  check_levels(levels);
  check_shape(values.size(), count, height, width);
  LevelBatch b{count, height, width, levels, std::vector<uint8_t>(values.size())};
  for (size_t k = 0; k < values.size(); ++k) {
    F v = values[k];
    if (!(v >= F(0) && v <= F(1))) {  // also catches NaN
      throw std::invalid_argument(what + ": float pixel " + std::to_string(k) + " is " +
                                  std::to_string(double(v)) + ", outside [0, 1]");
    }
    double q = std::floor(double(v) * levels);
    b.pixels[k] = uint8_t(std::min<double>(q, levels - 1));
  }
  return b;
}

}  // namespace

std::vector<Offset> offsets_from(std::span<const int> distances,
                                 std::span<const double> angles_deg) {
  std::vector<Offset> out;
  for (int d : distances) {
    if (d < 1) throw std::invalid_argument("distance must be >= 1, got " + std::to_string(d));
    for (double a : angles_deg) {
      if (!std::isfinite(a)) throw std::invalid_argument("angle is not a finite number");
      double rad = a * std::numbers::pi / 180.0;
      // skimage: row offset round(sin a * d), column offset round(cos a * d).
      out.push_back({int(std::lround(std::cos(rad) * d)), int(std::lround(std::sin(rad) * d))});
    }
  }
  return out;
}

LevelBatch quantize_u8(std::span<const uint8_t> values, size_t count, int height, int width,
                       int levels) {
  check_levels(levels);
  check_shape(values.size(), count, height, width);
  LevelBatch b{count, height, width, levels, std::vector<uint8_t>(values.size())};
  for (size_t k = 0; k < values.size(); ++k)
    b.pixels[k] = uint8_t((unsigned(values[k]) * levels) >> 8);
  return b;
}

LevelBatch quantize_float(std::span<const float> values, size_t count, int height, int width,
                          int levels, const std::string& what) {
  return quantize_real(values, count, height, width, levels, what);
}

LevelBatch quantize_double(std::span<const double> values, size_t count, int height, int width,
                           int levels, const std::string& what) {
  return quantize_real(values, count, height, width, levels, what);
}

LevelBatch tiles_of(const LevelBatch& images, int tile_h, int tile_w) {
  if (tile_h <= 0 || tile_w <= 0) throw std::invalid_argument("tile size must be positive");
  int ty = images.height / tile_h, tx = images.width / tile_w;
  if (ty == 0 || tx == 0) {
    throw std::invalid_argument("tile " + std::to_string(tile_h) + "x" + std::to_string(tile_w) +
                                " is larger than the " + std::to_string(images.height) + "x" +
                                std::to_string(images.width) + " image");
  }
  LevelBatch out{images.count * size_t(ty) * size_t(tx), tile_h, tile_w, images.levels, {}};
  out.pixels.reserve(out.count * size_t(tile_h) * size_t(tile_w));
  size_t image_px = size_t(images.height) * size_t(images.width);
  for (size_t n = 0; n < images.count; ++n) {
    const uint8_t* img = images.pixels.data() + n * image_px;
    for (int by = 0; by < ty; ++by)
      for (int bx = 0; bx < tx; ++bx)
        for (int y = 0; y < tile_h; ++y) {
          const uint8_t* row = img + size_t(by * tile_h + y) * images.width + size_t(bx) * tile_w;
          out.pixels.insert(out.pixels.end(), row, row + tile_w);
        }
  }
  return out;
}

size_t pair_count(Offset o, int height, int width) {
  long h = long(height) - std::labs(o.dy), w = long(width) - std::labs(o.dx);
  return h > 0 && w > 0 ? size_t(h) * size_t(w) : 0;
}

void validate(const LevelBatch& batch, const GlcmOptions& options) {
  check_levels(batch.levels);
  if (batch.count == 0) throw std::invalid_argument("no image in the batch");
  check_shape(batch.pixels.size(), batch.count, batch.height, batch.width);
  if (options.offsets.empty()) throw std::invalid_argument("no offset given");
  for (Offset o : options.offsets) {
    if (o.dx == 0 && o.dy == 0)
      throw std::invalid_argument("offset (0, 0) pairs a pixel with itself");
    if (pair_count(o, batch.height, batch.width) == 0) {
      throw std::invalid_argument("offset (" + std::to_string(o.dx) + ", " + std::to_string(o.dy) +
                                  ") leaves no pixel pair in a " + std::to_string(batch.height) +
                                  "x" + std::to_string(batch.width) + " image");
    }
  }
  for (uint8_t v : batch.pixels) {
    if (v >= batch.levels) {
      throw std::invalid_argument("grey level " + std::to_string(v) + " >= levels " +
                                  std::to_string(batch.levels));
    }
  }
}

size_t matrix_count(const LevelBatch& batch, const GlcmOptions& options) {
  return batch.count * (options.average ? 1 : options.offsets.size());
}

std::vector<double> glcm_cpu(const LevelBatch& batch, const GlcmOptions& options) {
  validate(batch, options);
  const size_t L = size_t(batch.levels), LL = L * L, A = options.offsets.size();
  const int H = batch.height, W = batch.width;
  std::vector<double> out(matrix_count(batch, options) * LL, 0.0);
  std::vector<uint32_t> counts(LL);
  for (size_t n = 0; n < batch.count; ++n) {
    const uint8_t* img = batch.pixels.data() + n * size_t(H) * size_t(W);
    for (size_t a = 0; a < A; ++a) {
      Offset o = options.offsets[a];
      std::fill(counts.begin(), counts.end(), 0u);
      for (int r = 0; r < H; ++r) {
        int rr = r + o.dy;
        if (rr < 0 || rr >= H) continue;
        for (int c = 0; c < W; ++c) {
          int cc = c + o.dx;
          if (cc < 0 || cc >= W) continue;
          ++counts[size_t(img[size_t(r) * W + c]) * L + img[size_t(rr) * W + cc]];
        }
      }
      double total = double(pair_count(o, H, W)) * (options.symmetric ? 2.0 : 1.0);
      double weight = options.average ? 1.0 / double(A) : 1.0;
      double* m = out.data() + (options.average ? n : n * A + a) * LL;
      for (size_t i = 0; i < L; ++i)
        for (size_t j = 0; j < L; ++j) {
          double c = counts[i * L + j] + (options.symmetric ? counts[j * L + i] : 0u);
          m[i * L + j] += c / total * weight;
        }
    }
  }
  return out;
}

}  // namespace vkt::texture
