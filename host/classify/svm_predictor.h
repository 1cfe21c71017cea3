// SPDX-License-Identifier: Apache-2.0
// The SVM resident on a device (SvmPredictor).
#pragma once
#include <memory>
#include <span>

#include "host/classify/kernel_distance.h"
#include "host/classify/svm_model.h"

namespace vkt::classify {

// A model resident on the device: pipeline built and support vectors uploaded once, so that
// each predict() is one upload, one dispatch, one download and the host coupling (what a
// vehicle does per frame; svm_predict_vulkan builds all of that per call).
class SvmPredictor {
 public:
  SvmPredictor(Context& ctx, const SvmModel& model);
  SvmPrediction predict(std::span<const float> x, Profiler* profiler = nullptr);

 private:
  Context& ctx_;
  const SvmModel& model_;
  KernelDistancePass pass_;
  KernelRefsGpu refs_;
  Buffer<float> scale_;
  std::unique_ptr<Buffer<float>> queries_, out_;
  CommandList list_;
  uint32_t recorded_rows_ = 0;
};

}  // namespace vkt::classify
