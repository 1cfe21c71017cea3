#include "host/fusion/patch_classifier.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "host/fusion/pipeline.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"

namespace vkt::fusion {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

// Preprocessing and SVM of one sensor, resident; buffers and the recorded list per row count.
struct PatchClassifier::Sensor {
  Sensor(Context* ctx, const SensorModel& m) : ctx(ctx), model(m) {
    if (!ctx) return;
    pass = std::make_unique<classify::PreprocessPass>(*ctx, m.pre);
    svm = std::make_unique<classify::SvmPredictor>(*ctx, m.svm);
    list = std::make_unique<CommandList>(*ctx);
  }
  std::vector<float> preprocess(const std::vector<float>& x) {
    if (!ctx) return model.pre.apply_cpu(x);
    uint32_t n = uint32_t(x.size() / model.pre.in_dims);
    if (n != rows) {
      in = std::make_unique<Buffer<float>>(*ctx, size_t(n) * model.pre.in_dims);
      out = std::make_unique<Buffer<float>>(*ctx, size_t(n) * model.pre.out_dims);
      list->begin();
      list->begin_region("pca_project");
      pass->record(*list, *in, n, *out);
      list->end_region();
      list->end();
      rows = n;
    }
    in->upload(x);
    list->run();
    return out->download();
  }
  classify::SvmPrediction predict(const std::vector<float>& x) {
    return ctx ? svm->predict(x) : classify::svm_predict_cpu(model.svm, x);
  }
  Context* ctx;
  const SensorModel& model;
  std::unique_ptr<classify::PreprocessPass> pass;
  std::unique_ptr<classify::SvmPredictor> svm;
  std::unique_ptr<CommandList> list;
  std::unique_ptr<Buffer<float>> in, out;
  uint32_t rows = 0;
};

PatchClassifier::PatchClassifier(Context* ctx, const TrainedModels& models,
                                 const FeatureConfig& features, const LrfGeometry& down,
                                 const LrfGeometry& fwd, size_t window)
    : ctx_(ctx),
      models_(models),
      fc_(features),
      down_(down),
      fwd_(fwd),
      window_(std::max<size_t>(2, window)) {
  for (int s = 0; s < kSensorCount; ++s) sensor_[s] = std::make_unique<Sensor>(ctx, models[s]);
}

PatchClassifier::~PatchClassifier() = default;

std::vector<float> PatchClassifier::psd(
    size_t rows, size_t length, double dx, const spectral::BinGrid& grid,
    const std::vector<float>& profiles,
    std::map<size_t, std::unique_ptr<spectral::SpectrumPlan>>& cache) {
  if (rows == 0) return {};
  if (!ctx_) return binned_psd(nullptr, profiles, length, dx, grid, nullptr, "psd");
  auto& plan = cache[rows];
  if (!plan) {
    spectral::SpectrumPlan::Config c;
    c.count = rows;
    c.length = length;
    c.options.dx = dx;
    c.options.detrend = spectral::Detrend::Linear;
    c.bins = true;
    c.grid = grid;
    plan = std::make_unique<spectral::SpectrumPlan>(*ctx_, c);
  }
  std::vector<float> out(rows * grid.count());
  plan->run(profiles, out);
  flush_psd_rounding(out, grid.count());
  return out;
}

std::array<std::vector<float>, kSensorCount> PatchClassifier::features(const PatchInput& p) {
  std::array<std::vector<float>, kSensorCount> f;
  // Accelerometer: one profile.
  auto t0 = Clock::now();
  if (p.road.size() != fc_.profile_samples)
    throw std::invalid_argument("patch: road profile has " + std::to_string(p.road.size()) +
                                " samples, expected " + std::to_string(fc_.profile_samples));
  f[kAccelerometer] = psd(1, fc_.profile_samples, kPatchLength / double(fc_.profile_samples),
                          fc_.accel_grid, p.road, road_plans_);
  band_limit_psd(f[kAccelerometer], fc_.accel_grid, fc_.accel_n_hi);
  if (fc_.psd_db) psd_to_db(f[kAccelerometer]);
  ms_.features[kAccelerometer] = ms_since(t0);
  // Scanners: lateral profiles, PSD per scan, mean over the patch.
  auto scanner = [&](const std::vector<float>& ranges, const LrfGeometry& g, auto& cache) {
    if (ranges.size() % size_t(g.beams))
      throw std::invalid_argument("patch: scans are not rows of the beam count");
    std::vector<size_t> kept;
    std::vector<float> prof = lateral_profiles(ranges, g, fc_.lateral_samples, kept);
    std::vector<float> per = psd(kept.size(), fc_.lateral_samples,
                                 g.roi_m / double(fc_.lateral_samples), fc_.lrf_grid, prof, cache);
    size_t bins = fc_.lrf_grid.count();
    if (kept.empty()) return std::vector<float>{};
    std::vector<double> sum(bins, 0.0);
    for (size_t r = 0; r < kept.size(); ++r)
      for (size_t b = 0; b < bins; ++b) sum[b] += per[r * bins + b];
    std::vector<float> mean(bins);
    for (size_t b = 0; b < bins; ++b) mean[b] = float(sum[b] / double(kept.size()));
    if (fc_.psd_db) psd_to_db(mean);
    return mean;
  };
  t0 = Clock::now();
  f[kLrfForward] = scanner(p.lrf_fwd, fwd_, fwd_plans_);
  ms_.features[kLrfForward] = ms_since(t0);
  t0 = Clock::now();
  f[kLrfDown] = scanner(p.lrf_down, down_, down_plans_);
  ms_.features[kLrfDown] = ms_since(t0);
  // Camera: GLCM features per frame.
  t0 = Clock::now();
  size_t pixels = size_t(p.height) * size_t(p.width);
  if (pixels == 0 || p.frames.size() % pixels)
    throw std::invalid_argument("patch: frames are not H x W images");
  size_t frames = p.frames.size() / pixels;
  if (frames > 0) {
    texture::LevelBatch batch =
        texture::quantize_u8(p.frames, frames, p.height, p.width, fc_.glcm_levels);
    std::vector<float> all;
    if (ctx_) {
      auto& g = glcm_[frames];
      if (!g)
        g = std::make_unique<texture::GlcmVulkan>(*ctx_, frames, p.height, p.width, fc_.glcm_levels,
                                                  camera_glcm_options(),
                                                  texture::paper_conventions());
      all = g->run(batch);
    } else {
      auto f = texture::features_cpu(texture::glcm_cpu(batch, camera_glcm_options()),
                                     fc_.glcm_levels, texture::paper_conventions());
      all.assign(f.begin(), f.end());
    }
    std::vector<int> which = texture::parse_features("all");
    f[kCamera] = texture::select_features<float>(all, which);
  }
  ms_.features[kCamera] = ms_since(t0);
  return f;
}

PatchOutput PatchClassifier::classify(const PatchInput& p) {
  auto start = Clock::now();
  auto f = features(p);
  PatchOutput out;
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    out.label[s] = -1;
    out.confidence[s] = 0;
    if (!f[s].empty()) {
      std::vector<float> x = sensor_[s]->preprocess(f[s]);
      classify::SvmPrediction pred = sensor_[s]->predict(x);
      std::vector<int32_t> label;
      std::vector<float> probs;
      terrain_probabilities(models_[s].svm, pred, label, probs);
      std::vector<int32_t> patch_of(label.size(), 0);
      PatchLabels v = majority_vote(patch_of, label, probs, 1, kTerrainCount);
      out.label[s] = v.label[0];
      out.confidence[s] = v.confidence[0];
    }
    ms_.classify[s] = ms_since(t0);
  }
  // Fusion: the chain MRF over the window of the last patches.
  auto t0 = Clock::now();
  for (int s = 0; s < kSensorCount; ++s) {
    PatchLabels& c = chain_[s];
    c.label.push_back(out.label[s]);
    c.confidence.push_back(out.confidence[s]);
    if (c.size() > window_) {
      c.label.erase(c.label.begin());
      c.confidence.erase(c.confidence.begin());
    }
  }
  ChainMrf mrf;
  mrf.forward = scaled(chain_[kLrfForward], models_[kLrfForward].weight);
  mrf.others = {scaled(chain_[kCamera], models_[kCamera].weight),
                scaled(chain_[kAccelerometer], models_[kAccelerometer].weight),
                scaled(chain_[kLrfDown], models_[kLrfDown].weight)};
  mrf.cost = {models_[kLrfForward].cost, models_[kCamera].cost, models_[kAccelerometer].cost,
              models_[kLrfDown].cost};
  mrf.start = models_[kLrfForward].icm_start;
  out.fused = chain_mrf_icm(mrf).labels.back();
  ms_.fusion = ms_since(t0);
  ms_.total = ms_since(start);
  return out;
}

}  // namespace vkt::fusion
