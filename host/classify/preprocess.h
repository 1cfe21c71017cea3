// SPDX-License-Identifier: Apache-2.0
// Preprocessing before a classifier: per-column normalisation fitted on the training data, then
// optional PCA (Eigen), fitted per feature group; the projection runs on the GPU
// (shaders/preprocess_pca.comp) or on the CPU (the reference, in double).
//
// Definitions (the same as scikit-learn's, so figures compare):
//   minmax:  x' = (x - min) / (max - min), min/max of the training column (seed 001 Sec. 4.1:
//            [0,1] on the training data; new data may fall outside [0,1] and is not clipped).
//   zscore:  x' = (x - mean) / std, population std (ddof = 0).
//   A constant training column gets scale 1 (so it maps to 0 on the training data), as sklearn.
//   PCA:     per feature group g, the covariance (ddof = 1) of the normalised training columns
//            of g; components sorted by decreasing variance; each component's sign is chosen so
//            that its largest-magnitude entry is positive (deterministic output).
//            k per group: a count (capped at the group's size) or the smallest k whose
//            cumulative explained-variance ratio reaches a fraction (seed 002 keeps 90 %).
//   Output groups: the per-group k's, so sigma per group (PNN) still applies after PCA.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "runtime/vkt.h"

namespace vkt::classify {

enum class Normalisation { None, MinMax, ZScore };
Normalisation parse_normalisation(const std::string& name);  // "none", "minmax", "zscore"
std::string to_string(Normalisation n);

struct PcaChoice {
  uint32_t count = 0;            // > 0: keep this many components per group
  double variance_fraction = 0;  // in (0, 1]: keep the fewest reaching this fraction
  bool enabled() const { return count > 0 || variance_fraction > 0; }
};

struct Preprocessor {
  Normalisation normalisation = Normalisation::None;
  uint32_t in_dims = 0, out_dims = 0;
  std::vector<uint32_t> groups_in, groups_out;  // dims per feature group, before and after PCA
  std::vector<double> offset, scale;            // x' = (x - offset) * scale, per input column
  bool pca = false;
  std::vector<double> mean;                      // PCA mean of x' per input column (0 without PCA)
  std::vector<double> components;                // in_dims x out_dims, block diagonal by group
  std::vector<double> explained_variance;        // per output column
  std::vector<double> explained_variance_ratio;  // per output column, within its group

  // N x in_dims -> N x out_dims, in double, rounded to float at the end.
  std::vector<float> apply_cpu(std::span<const float> x) const;
  nlohmann::json to_json() const;
  static Preprocessor from_json(const nlohmann::json& j);
};

// groups: dims per feature group (empty = one group of all dims). Throws std::invalid_argument
// on empty data, sizes that do not divide, groups that do not sum to dims, or non-finite values.
Preprocessor fit_preprocessor(std::span<const float> x, uint32_t dims, std::vector<uint32_t> groups,
                              Normalisation normalisation, PcaChoice pca);

// Throws std::invalid_argument naming the first NaN/inf (row, column) of an N x dims array.
void check_finite(std::span<const float> x, uint32_t dims, const std::string& what);

// Push constants of shaders/preprocess_pca.comp.
struct PcaProjectPush {
  uint32_t rows, dims, outputs, project;
};
static_assert(sizeof(PcaProjectPush) == 16);

// The projection on the device: parameters uploaded once, recorded into any command list.
class PreprocessPass {
 public:
  PreprocessPass(Context& ctx, const Preprocessor& p);
  void record(CommandList& list, const Buffer<float>& x, uint32_t rows, Buffer<float>& y);
  uint32_t out_dims() const { return out_dims_; }

 private:
  uint32_t in_dims_, out_dims_;
  bool project_;
  std::unique_ptr<Kernel> kernel_;
  std::unique_ptr<Buffer<float>> a_, c_, w_;
};

std::vector<float> preprocess_vulkan(Context& ctx, const Preprocessor& p, std::span<const float> x,
                                     Profiler* profiler = nullptr);

}  // namespace vkt::classify
