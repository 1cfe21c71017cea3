// SPDX-License-Identifier: Apache-2.0
#include "host/classify/svm_predictor.h"

#include <libsvm/svm.h>

#include <vector>

#include "host/classify/svm_libsvm.h"

namespace vkt::classify {

using namespace svm_detail;

SvmPredictor::SvmPredictor(Context& ctx, const SvmModel& model)
    : ctx_(ctx),
      model_(model),
      pass_(ctx, KernelMode::Weighted, model.refs()),
      refs_(ctx, model.refs()),
      scale_(ctx, std::span<const float>(rbf_scale(model))),
      list_(ctx) {}

SvmPrediction SvmPredictor::predict(std::span<const float> x, Profiler* profiler) {
  check_input(model_, x);
  const uint32_t n = uint32_t(x.size() / model_.dims());
  SvmPrediction p;
  if (n == 0) return p;
  if (n != recorded_rows_) {  // buffers and the recorded list are reused while the size stays
    queries_ = std::make_unique<Buffer<float>>(ctx_, size_t(n) * model_.dims());
    out_ = std::make_unique<Buffer<float>>(ctx_,
                                           size_t(n) * model_.classes() * (model_.classes() - 1));
    list_.begin();
    list_.begin_region("svm_kernel_distance");
    pass_.record(list_, *queries_, n, refs_, scale_, *out_);
    list_.end_region();
    list_.end();
    recorded_rows_ = n;
  }
  queries_->upload(x);
  list_.run(profiler);
  auto sums = out_->download();
  Profiler::CpuScope scope(profiler, "svm_coupling");
  p.decision = svm_decisions_from_sums(model_, std::vector<double>(sums.begin(), sums.end()));
  svm_finish_prediction(model_, p);
  return p;
}

}  // namespace vkt::classify
