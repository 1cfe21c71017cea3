// SPDX-License-Identifier: Apache-2.0
// Striper features (seed 002 Sec. 2.2): per image, the laser line -> terrain profile ->
// detrended FFT magnitude (x_f before PCA), and the GLCM texture of the image (x_t).
//
// Definitions chosen here (002 leaves them open):
//  * Profile: the triangulated points (x lateral, y height) of the columns with a line, linearly
//    interpolated onto a uniform grid of `profile_length` (512) samples over x in
//    [-profile_half_width_m, +profile_half_width_m) (0.40 m, 0.78 mm spacing; the image spans
//    0.45 m, so the grid stays inside it); gaps are bridged linearly, beyond the ends the end
//    value is held. A fixed grid gives every image the same spectrum length (002's y[n] has "the
//    length of the number of laser points", which PCA cannot take).
//  * x_f (raw): |Y[k]|, k = 0..L/2, of the profile after removing its least-squares line (slope
//    and DC, 002 Sec. 2.2.1): host/spectral magnitude scaling (numpy's abs(rfft(y))), in metres.
//  * x_t: contrast, correlation, energy, homogeneity (002 Eq. 2-8, host/texture's paper
//    conventions) of one GLCM per image: a band of `band_rows` (64) rows centred on the median
//    line row, full width, quantised to `glcm_levels` (32) levels, offsets at distance 1 and
//    angles 0/45/90/135 degrees, symmetric, the four normalised matrices averaged. The band is
//    what the laser lights (the rest of an infrared striper image is dark noise), so the texture
//    is of the lit terrain, as 002's "localised texture analysis".
//  * An image whose line covers fewer than `min_line_fraction` (half) of the columns is rejected
//    with "<image>: laser line found in only K of W columns" (an empty line: "no laser line").
#pragma once
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "host/spectral/spectrum.h"
#include "host/striper/laser_line.h"
#include "host/texture/glcm_vulkan.h"

namespace vkt::striper {

struct FeatureConfig {
  LineParams line;
  uint32_t profile_length = 512;
  double profile_half_width_m = 0.20;
  double min_line_fraction = 0.5;
  int band_rows = 64;
  int glcm_levels = 32;

  double profile_step_m() const { return 2.0 * profile_half_width_m / profile_length; }
  uint32_t spectrum_bins() const { return profile_length / 2 + 1; }
};
inline constexpr int kTextureFeatures = 4;  // contrast, correlation, energy, homogeneity

// Features of a batch of images, row-major per image.
struct ImageFeatures {
  size_t count = 0;
  std::vector<float> profile;   // count x profile_length, metres
  std::vector<float> spectrum;  // count x spectrum_bins, |Y|
  std::vector<float> texture;   // count x 4
  void append(const ImageFeatures& other);
};

// The resampled profile of one image's line points (`what` names the image in errors).
std::vector<float> resample_profile(std::span<const LinePoint> line, const FeatureConfig& config,
                                    const std::string& what);
// First row of the texture band: centred on the median line row, inside the image.
int band_top(std::span<const LinePoint> line, int height, int band_rows);

// Runs the stages on Vulkan when `ctx` is given (line extraction, FFT, GLCM on the GPU;
// resampling and the band crop on the host), on the CPU references otherwise. Buffers and
// plans are made once per batch size and reused.
class FeatureExtractor {
 public:
  FeatureExtractor(Context* ctx, const Calibration& calibration, FeatureConfig config = {},
                   int max_batch = 64);
  ~FeatureExtractor();
  // pixels: images x height x width (the calibration's size); names: one per image (errors).
  ImageFeatures run(std::span<const uint8_t> pixels, int images, std::span<const std::string> names,
                    Profiler* profiler = nullptr);
  const FeatureConfig& config() const { return config_; }
  int max_batch() const { return max_batch_; }

 private:
  struct GpuPlans;
  GpuPlans& plans_for(int images);
  Context* ctx_;
  Calibration calibration_;
  FeatureConfig config_;
  int max_batch_;
  std::unique_ptr<LineExtractor> line_;
  std::map<int, std::unique_ptr<GpuPlans>> plans_;
};

}  // namespace vkt::striper
