// SPDX-License-Identifier: Apache-2.0
// The striper classifier (seed 002 Sec. 2.2-2.4): x_f = PCA(10) of the FFT magnitude, x_t = the
// four GLCM features, x_c = [x_f, x_t], and a PNN with one smoothing factor per feature group
// (Eq. 14-16), sigma_f and sigma_t chosen on the validation set.
//
// Preprocessing (fitted on the training set only): x_f: PCA on the raw |Y| (no scaling, so the
// components hold "Fourier transform energy" as 002 says), 10 components; x_t: z-scored (the
// four features differ by orders of magnitude, which 002 leaves unaddressed; one sigma_t over
// raw values would weigh contrast alone). The PNN, the sigma sweep and the projection are
// host/classify's (pnn.h, preprocess.h); the class sums run on the GPU when a context is given.
#pragma once
#include <string>
#include <vector>

#include "host/classify/pnn.h"
#include "host/classify/preprocess.h"
#include "host/striper/features.h"

namespace vkt::striper {

enum class FeatureSet { Frequency = 0, Texture = 1, Combined = 2 };
const char* feature_set_name(FeatureSet s);             // "frequency", "texture", "combined"
FeatureSet parse_feature_set(const std::string& name);  // throws std::invalid_argument

struct StriperClassifier {
  FeatureSet set = FeatureSet::Combined;
  classify::Preprocessor frequency, texture;
  classify::PnnModel pnn;
  classify::SigmaSweepResult sweep;
  double frequency_variance_kept = 0;  // explained-variance ratio of the kept components

  // The classifier's input vectors, N x pnn.dims().
  std::vector<float> vectors(const ImageFeatures& f) const;
  std::vector<int32_t> predict(Context* ctx, const ImageFeatures& f,
                               Profiler* profiler = nullptr) const;
};

// The PNN class sums on the device with everything allocated and recorded once: the per-image
// path of a running striper (one_shot pnn_predict_vulkan builds its pipeline on every call).
class PnnRunner {
 public:
  PnnRunner(Context& ctx, const StriperClassifier& classifier, uint32_t max_images = 1);
  std::vector<int32_t> predict(const ImageFeatures& f, Profiler* profiler = nullptr);

 private:
  const StriperClassifier& classifier_;
  uint32_t max_images_;
  classify::KernelDistancePass pass_;
  classify::KernelRefsGpu refs_;
  Buffer<float> queries_, scale_, sums_;
  CommandList list_;
  uint32_t recorded_ = 0;
};

StriperClassifier fit_classifier(Context* ctx, FeatureSet set, const ImageFeatures& train,
                                 std::span<const int32_t> train_labels,
                                 const ImageFeatures& validation,
                                 std::span<const int32_t> validation_labels, uint32_t pca_dims = 10,
                                 Profiler* profiler = nullptr);

}  // namespace vkt::striper
