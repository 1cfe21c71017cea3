// SPDX-License-Identifier: Apache-2.0
#include "host/striper/classifier.h"

#include <algorithm>
#include <stdexcept>

namespace vkt::striper {

const char* feature_set_name(FeatureSet s) {
  switch (s) {
    case FeatureSet::Frequency: return "frequency";
    case FeatureSet::Texture: return "texture";
    case FeatureSet::Combined: return "combined";
  }
  return "?";
}

FeatureSet parse_feature_set(const std::string& name) {
  if (name == "frequency") return FeatureSet::Frequency;
  if (name == "texture") return FeatureSet::Texture;
  if (name == "combined") return FeatureSet::Combined;
  throw std::invalid_argument("unknown feature set '" + name +
                              "' (frequency, texture or combined)");
}

std::vector<float> StriperClassifier::vectors(const ImageFeatures& f) const {
  std::vector<float> xf, xt;
  if (set != FeatureSet::Texture) xf = frequency.apply_cpu(f.spectrum);
  if (set != FeatureSet::Frequency) xt = texture.apply_cpu(f.texture);
  if (set == FeatureSet::Frequency) return xf;
  if (set == FeatureSet::Texture) return xt;
  const size_t df = frequency.out_dims, dt = texture.out_dims;
  std::vector<float> x(f.count * (df + dt));
  for (size_t i = 0; i < f.count; ++i) {
    std::copy_n(xf.begin() + i * df, df, x.begin() + i * (df + dt));
    std::copy_n(xt.begin() + i * dt, dt, x.begin() + i * (df + dt) + df);
  }
  return x;
}

std::vector<int32_t> StriperClassifier::predict(Context* ctx, const ImageFeatures& f,
                                                Profiler* profiler) const {
  std::vector<float> x;
  {
    Profiler::CpuScope s(profiler, "pca + normalise");
    x = vectors(f);
  }
  if (ctx) return classify::pnn_predict_vulkan(*ctx, pnn, x, profiler).labels;
  Profiler::CpuScope s(profiler, "pnn (cpu)");
  return classify::pnn_predict_cpu(pnn, x).labels;
}

PnnRunner::PnnRunner(Context& ctx, const StriperClassifier& c, uint32_t max_images)
    : classifier_(c),
      max_images_(std::max(1u, max_images)),
      pass_(ctx, classify::KernelMode::LogSum, c.pnn.refs),
      refs_(ctx, c.pnn.refs),
      queries_(ctx, size_t(max_images_) * c.pnn.dims()),
      scale_(ctx, std::span<const float>(classify::pnn_scale(c.pnn.groups, c.pnn.sigma))),
      sums_(ctx, size_t(max_images_) * c.pnn.classes()),
      list_(ctx) {}

std::vector<int32_t> PnnRunner::predict(const ImageFeatures& f, Profiler* profiler) {
  if (f.count == 0 || f.count > max_images_)
    throw std::invalid_argument("striper: PNN batch size out of range");
  std::vector<float> x;
  {
    Profiler::CpuScope s(profiler, "pca + normalise");
    x = classifier_.vectors(f);
  }
  queries_.upload(x);
  const uint32_t n = uint32_t(f.count);
  if (recorded_ != n) {
    list_.begin();
    list_.begin_region("kernel_distance (pnn)");
    pass_.record(list_, queries_, n, refs_, scale_, sums_);
    list_.end_region();
    list_.end();
    recorded_ = n;
  }
  list_.run(profiler);
  std::vector<float> sums(size_t(n) * classifier_.pnn.classes());
  sums_.download(sums);
  return classify::pnn_from_log_sums(classifier_.pnn, std::vector<double>(sums.begin(), sums.end()))
      .labels;
}

StriperClassifier fit_classifier(Context* ctx, FeatureSet set, const ImageFeatures& train,
                                 std::span<const int32_t> train_labels,
                                 const ImageFeatures& validation,
                                 std::span<const int32_t> validation_labels, uint32_t pca_dims,
                                 Profiler* profiler) {
  if (train.count == 0 || train.count != train_labels.size())
    throw std::invalid_argument("striper: empty or unlabelled training set");
  StriperClassifier c;
  c.set = set;
  std::vector<uint32_t> groups;
  if (set != FeatureSet::Texture) {
    const uint32_t bins = uint32_t(train.spectrum.size() / train.count);
    classify::PcaChoice pca;
    pca.count = pca_dims;
    c.frequency =
        classify::fit_preprocessor(train.spectrum, bins, {}, classify::Normalisation::None, pca);
    for (double r : c.frequency.explained_variance_ratio) c.frequency_variance_kept += r;
    groups.push_back(c.frequency.out_dims);
  }
  if (set != FeatureSet::Frequency) {
    c.texture = classify::fit_preprocessor(train.texture, kTextureFeatures, {},
                                           classify::Normalisation::ZScore, {});
    groups.push_back(c.texture.out_dims);
  }
  auto x = c.vectors(train);
  uint32_t dims = 0;
  for (uint32_t g : groups) dims += g;
  c.pnn = classify::pnn_fit(x, dims, train_labels, groups, std::vector<double>(groups.size(), 1.0));
  auto xv = c.vectors(validation);
  c.sweep = classify::pnn_select_sigma(ctx, c.pnn, xv, validation_labels, profiler);
  return c;
}

}  // namespace vkt::striper
