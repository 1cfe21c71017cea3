// SPDX-License-Identifier: Apache-2.0
// The camera's features (sensor_features.h): GLCM texture features per frame; frames vote per
// patch.
#include <map>
#include <memory>
#include <stdexcept>

#include "host/fusion/sensor_features.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"

namespace vkt::fusion {

texture::GlcmOptions camera_glcm_options() {
  texture::GlcmOptions o;
  std::vector<int> d{1};
  std::vector<double> angles{0, 45, 90, 135};
  o.offsets = texture::offsets_from(d, angles);
  o.symmetric = true;
  o.average = false;
  return o;
}

namespace {

constexpr size_t kAngles = 4;  // camera_glcm_options

// The CPU reference of the frames' GLCM features: [frame * angle][kFeatureCount].
std::vector<float> glcm_features_cpu(const texture::LevelBatch& batch, int levels) {
  auto f = texture::features_cpu(texture::glcm_cpu(batch, camera_glcm_options()), levels,
                                 texture::paper_conventions());
  return std::vector<float>(f.begin(), f.end());
}

// All twenty features per angle: frame-major, then angle, then feature, i.e. frames x 80.
std::vector<float> select_camera_features(const std::vector<float>& all) {
  return texture::select_features<float>(all, texture::parse_features("all"));
}
uint32_t camera_dims() { return uint32_t(texture::parse_features("all").size() * kAngles); }

class CameraStage : public PatchFeatureStage {
 public:
  CameraStage(Context* ctx, int levels) : ctx_(ctx), levels_(levels) {}
  std::vector<float> run(const PatchInput& p) override {
    size_t pixels = size_t(p.height) * size_t(p.width);
    if (pixels == 0 || p.frames.size() % pixels)
      throw std::invalid_argument("patch: frames are not H x W images");
    size_t frames = p.frames.size() / pixels;
    if (frames == 0) return {};
    texture::LevelBatch batch = texture::quantize_u8(p.frames, frames, p.height, p.width, levels_);
    if (!ctx_) return select_camera_features(glcm_features_cpu(batch, levels_));
    auto& g = glcm_[frames];
    if (!g)
      g = std::make_unique<texture::GlcmVulkan>(*ctx_, frames, p.height, p.width, levels_,
                                                camera_glcm_options(),
                                                texture::paper_conventions());
    return select_camera_features(g->run(batch));
  }

 private:
  Context* ctx_;
  int levels_;
  std::map<size_t, std::unique_ptr<texture::GlcmVulkan>> glcm_;  // per frame count
};

SensorFeatures camera_features(const DriveInput& d) {
  const DriveLog& log = d.log;
  size_t frames = log.camera_t.size();
  texture::LevelBatch batch = texture::quantize_u8(log.camera, frames, log.camera_height,
                                                   log.camera_width, d.config.glcm_levels);
  std::vector<float> all;  // [frame * angle][kFeatureCount]
  if (d.ctx) {
    all = texture::glcm_features_vulkan(*d.ctx, batch, camera_glcm_options(),
                                        texture::paper_conventions(), d.profiler);
  } else {
    Profiler::CpuScope s(d.profiler, "glcm");
    all = glcm_features_cpu(batch, d.config.glcm_levels);
  }
  SensorFeatures out;
  out.x = select_camera_features(all);
  out.dims = camera_dims();
  for (size_t f = 0; f < frames; ++f)
    out.patch.push_back(patch_at(d, log.camera_t[f], log.camera_footprint_m));
  return out;
}

std::unique_ptr<PatchFeatureStage> camera_stage(Context* ctx, const FeatureConfig& c,
                                                const SensorRig&) {
  return std::make_unique<CameraStage>(ctx, c.glcm_levels);
}

}  // namespace

const SensorFeatureCode kCameraFeatures{camera_features, camera_stage};

}  // namespace vkt::fusion
