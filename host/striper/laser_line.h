// SPDX-License-Identifier: Apache-2.0
// Laser-line extraction (shaders/laser_line_extract.comp): the line's sub-pixel row in every
// image column, then its laser-plane coordinates (x, y) through the calibration (002 Sec. 2.2.1).
//
// Peak finder (documented choice: centre of mass, not a Gaussian fit): per column, the brightest
// row (the middle of its first run of equal maxima); no line when the peak rises less than
// `min_contrast` grey levels above the column mean; otherwise the centre of mass, within
// +- `half_window` rows of the peak, of the intensity above t = (peak + mean) / 2 (integer
// arithmetic, so CPU and GPU agree exactly up to the final float division).
// Output per column: LinePoint{row, x, y, strength = peak - mean}; no line: {-1, 0, 0, 0}.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "host/striper/calibration.h"
#include "runtime/vkt.h"

namespace vkt::striper {

struct LineParams {
  uint32_t half_window = 5;
  uint32_t min_contrast = 30;
};

struct LinePoint {
  float row, x, y, strength;
  bool valid() const { return strength > 0; }
};
static_assert(sizeof(LinePoint) == 16);

// Push constants of shaders/laser_line_extract.comp.
struct LineExtractPush {
  uint32_t width, height, images, half_window, min_contrast, pad[3];
  float h[12];  // H row-major (9 used)
};
static_assert(sizeof(LineExtractPush) == 80);

// `pixels`: `images` grey images of width x height, row-major, one after the other.
// `out`: images * width points.
void extract_line_cpu(const Calibration& calibration, std::span<const uint8_t> pixels, int width,
                      int height, int images, const LineParams& params, std::span<LinePoint> out);

// The Vulkan pass, with its buffers allocated once for up to `max_images` images per call.
class LineExtractor {
 public:
  LineExtractor(Context& ctx, const Calibration& calibration, int width, int height,
                int max_images = 1, LineParams params = {});
  void run(std::span<const uint8_t> pixels, int images, std::span<LinePoint> out,
           Profiler* profiler = nullptr);

 private:
  Context& ctx_;
  Calibration calibration_;
  int width_, height_, max_images_;
  LineParams params_;
  Kernel kernel_;
  Buffer<uint32_t> pixels_;
  Buffer<LinePoint> points_;
  CommandList list_;
  int recorded_images_ = -1;
};

}  // namespace vkt::striper
