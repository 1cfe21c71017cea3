// SPDX-License-Identifier: Apache-2.0
#include "host/striper/features.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "host/texture/features.h"

namespace vkt::striper {
namespace {

constexpr int kTextureColumns[kTextureFeatures] = {texture::kContrast, texture::kCorrelation,
                                                   texture::kEnergy, texture::kHomogeneity};

texture::GlcmOptions glcm_options() {
  texture::GlcmOptions o;
  const int distances[] = {1};
  const double angles[] = {0, 45, 90, 135};
  o.offsets = texture::offsets_from(distances, angles);
  o.symmetric = true;
  o.average = true;
  return o;
}

spectral::SpectrumOptions spectrum_options(const FeatureConfig& c) {
  spectral::SpectrumOptions o;
  o.dx = c.profile_step_m();
  o.detrend = spectral::Detrend::Linear;
  o.window = spectral::Window::None;
  o.scaling = spectral::Scaling::Magnitude;
  return o;
}

}  // namespace

void ImageFeatures::append(const ImageFeatures& o) {
  count += o.count;
  profile.insert(profile.end(), o.profile.begin(), o.profile.end());
  spectrum.insert(spectrum.end(), o.spectrum.begin(), o.spectrum.end());
  texture.insert(texture.end(), o.texture.begin(), o.texture.end());
}

std::vector<float> resample_profile(std::span<const LinePoint> line, const FeatureConfig& c,
                                    const std::string& what) {
  std::vector<std::pair<double, double>> pts;
  for (const LinePoint& p : line)
    if (p.valid() && std::isfinite(p.x) && std::isfinite(p.y)) pts.push_back({p.x, p.y});
  if (pts.empty()) throw std::runtime_error(what + ": no laser line found in the image");
  if (double(pts.size()) < c.min_line_fraction * double(line.size()))
    throw std::runtime_error(what + ": laser line found in only " + std::to_string(pts.size()) +
                             " of " + std::to_string(line.size()) + " columns");
  std::sort(pts.begin(), pts.end());
  std::vector<float> out(c.profile_length);
  const double step = c.profile_step_m();
  size_t j = 0;
  for (uint32_t k = 0; k < c.profile_length; ++k) {
    double x = -c.profile_half_width_m + (k + 0.5) * step;
    while (j + 1 < pts.size() && pts[j + 1].first < x) ++j;
    double y;
    if (x <= pts.front().first) {
      y = pts.front().second;
    } else if (j + 1 >= pts.size()) {
      y = pts.back().second;
    } else {
      auto [x0, y0] = pts[j];
      auto [x1, y1] = pts[j + 1];
      y = x1 > x0 ? y0 + (y1 - y0) * (x - x0) / (x1 - x0) : y0;
    }
    out[k] = float(y);
  }
  return out;
}

int band_top(std::span<const LinePoint> line, int height, int band_rows) {
  std::vector<float> rows;
  for (const LinePoint& p : line)
    if (p.valid()) rows.push_back(p.row);
  int band = std::min(band_rows, height);
  if (rows.empty()) return (height - band) / 2;
  std::nth_element(rows.begin(), rows.begin() + rows.size() / 2, rows.end());
  int top = int(std::lround(rows[rows.size() / 2])) - band / 2;
  return std::clamp(top, 0, height - band);
}

struct FeatureExtractor::GpuPlans {
  std::unique_ptr<spectral::SpectrumPlan> spectrum;
  std::unique_ptr<texture::GlcmVulkan> glcm;
};

FeatureExtractor::FeatureExtractor(Context* ctx, const Calibration& calibration,
                                   FeatureConfig config, int max_batch)
    : ctx_(ctx), calibration_(calibration), config_(config), max_batch_(std::max(1, max_batch)) {
  if (config_.profile_length < 8 || (config_.profile_length & (config_.profile_length - 1)))
    throw std::invalid_argument("striper: profile length must be a power of two >= 8");
  if (ctx_)
    line_ = std::make_unique<LineExtractor>(*ctx_, calibration_, calibration_.width,
                                            calibration_.height, max_batch_, config_.line);
}

FeatureExtractor::~FeatureExtractor() = default;

FeatureExtractor::GpuPlans& FeatureExtractor::plans_for(int images) {
  auto& p = plans_[images];
  if (!p) {
    p = std::make_unique<GpuPlans>();
    spectral::SpectrumPlan::Config sc;
    sc.count = size_t(images);
    sc.length = config_.profile_length;
    sc.options = spectrum_options(config_);
    p->spectrum = std::make_unique<spectral::SpectrumPlan>(*ctx_, sc);
    int band = std::min(config_.band_rows, calibration_.height);
    p->glcm = std::make_unique<texture::GlcmVulkan>(*ctx_, size_t(images), band, calibration_.width,
                                                    config_.glcm_levels, glcm_options(),
                                                    texture::paper_conventions());
  }
  return *p;
}

ImageFeatures FeatureExtractor::run(std::span<const uint8_t> pixels, int images,
                                    std::span<const std::string> names, Profiler* profiler) {
  const int W = calibration_.width, H = calibration_.height;
  if (images < 1 || images > max_batch_)
    throw std::invalid_argument("striper: batch of " + std::to_string(images) + " images");
  if (pixels.size() != size_t(W) * H * images || names.size() != size_t(images))
    throw std::invalid_argument("striper: pixels or names do not match the batch");
  // 1. the line, per column
  std::vector<LinePoint> line(size_t(W) * images);
  if (ctx_) {
    line_->run(pixels, images, line, profiler);
  } else {
    Profiler::CpuScope s(profiler, "laser_line_extract (cpu)");
    extract_line_cpu(calibration_, pixels, W, H, images, config_.line, line);
  }
  // 2. profiles and texture bands (host)
  ImageFeatures f;
  f.count = size_t(images);
  const int band = std::min(config_.band_rows, H);
  std::vector<uint8_t> bands(size_t(images) * band * W);
  {
    Profiler::CpuScope s(profiler, "profile_resample + band");
    f.profile.reserve(size_t(images) * config_.profile_length);
    for (int i = 0; i < images; ++i) {
      std::span<const LinePoint> li(line.data() + size_t(i) * W, size_t(W));
      auto prof = resample_profile(li, config_, names[i]);
      f.profile.insert(f.profile.end(), prof.begin(), prof.end());
      int top = band_top(li, H, band);
      std::copy_n(pixels.data() + (size_t(i) * H + top) * W, size_t(band) * W,
                  bands.data() + size_t(i) * band * W);
    }
  }
  auto levels = texture::quantize_u8(bands, size_t(images), band, W, config_.glcm_levels);
  // 3. spectrum and texture
  std::vector<float> all_texture;
  if (ctx_) {
    GpuPlans& p = plans_for(images);
    f.spectrum.resize(size_t(images) * config_.spectrum_bins());
    p.spectrum->run(f.profile, f.spectrum, profiler);
    all_texture = p.glcm->run(levels, profiler);
  } else {
    {
      Profiler::CpuScope s(profiler, "spectrum (cpu)");
      auto spec =
          spectral::spectrum_cpu(f.profile, config_.profile_length, spectrum_options(config_));
      f.spectrum.assign(spec.begin(), spec.end());
    }
    Profiler::CpuScope s(profiler, "glcm (cpu)");
    auto m = texture::glcm_cpu(levels, glcm_options());
    auto feats = texture::features_cpu(m, config_.glcm_levels, texture::paper_conventions());
    all_texture.assign(feats.begin(), feats.end());
  }
  f.texture.resize(size_t(images) * kTextureFeatures);
  for (int i = 0; i < images; ++i)
    for (int k = 0; k < kTextureFeatures; ++k)
      f.texture[size_t(i) * kTextureFeatures + k] =
          all_texture[size_t(i) * texture::kFeatureCount + kTextureColumns[k]];
  return f;
}

}  // namespace vkt::striper
