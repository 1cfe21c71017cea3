// SPDX-License-Identifier: Apache-2.0
// `vkterrain striper`: the experiments of seed 002 Sec. 3 on a data set written by
// `vkterrain simulate striper` (layout: host/striper/README.md).
//  * outdoor: per feature set, a classifier fitted on "train", sigma chosen on "validation",
//    confusion matrix on "test" (002 Tables 1-3: columns = tested terrain, rows = detected,
//    fractions of the tested terrain's images);
//  * update rule: the Pareto search over n = 1..20, eta = 0.5..1 (step 0.025) on the
//    leave-one-out PNN classes of the training set (002: "using training data") followed by the
//    validation set's classes, each in terrain order (three transitions each), the chosen
//    (n, eta) then applied to the test transition sequence: its robustness and maximum delay
//    (002 Sec. 3.3.5, Fig. 13-15);
//  * lighting (002 Sec. 3.3.6, Fig. 16): classifiers fitted on the 653 lux indoor set (even
//    images; sigma chosen on the odd ones), tested on 338, 293 and 0.24 lux (and the odd half at
//    653 lux);
//  * red sand (002 Table 4): the outdoor classifiers (trained on white sand only) applied to the
//    red-sand set: the fraction detected as each terrain.
#pragma once
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "host/striper/classifier.h"

namespace vkt::striper {

struct LabelledSet {
  std::vector<std::string> files;
  std::vector<int32_t> labels;
  ImageFeatures features;
};

// A data set directory: manifest.json + calibration.json + sets of PNG images.
class StriperDataset {
 public:
  explicit StriperDataset(const std::string& dir);  // throws "<path>: <what is wrong>"
  const Calibration& calibration() const { return calibration_; }
  bool has_set(const std::string& name) const;
  const nlohmann::json& manifest() const { return manifest_; }
  // Reads the set's images (each checked against the calibration's size) and extracts features.
  LabelledSet load(const std::string& set, FeatureExtractor& extractor,
                   Profiler* profiler = nullptr) const;
  // Indices into `set` of a transition sequence named in the manifest.
  std::vector<int32_t> sequence(const std::string& name, std::string* set) const;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  nlohmann::json manifest_;
  Calibration calibration_;
};

struct EvaluationOptions {
  std::vector<FeatureSet> sets = {FeatureSet::Frequency, FeatureSet::Texture, FeatureSet::Combined};
  uint32_t pca_dims = 10;
  int latency_images = 20;  // single images timed from pixels to class
  std::function<void(const std::string&)> progress;
};

struct EvaluationOutput {
  nlohmann::json result;                                   // the JSON the CLI prints and writes
  std::vector<std::pair<std::string, std::string>> files;  // name -> contents (svg)
};

EvaluationOutput evaluate_striper(Context* ctx, const std::string& dir,
                                  const EvaluationOptions& options, Profiler* profiler = nullptr);

std::string report_markdown(const nlohmann::json& result);

// Fig. 13-15: true terrain, classifier output and update-rule modes as three colour bars.
std::string sequence_svg(std::span<const int32_t> truth, std::span<const int32_t> predicted,
                         std::span<const int32_t> modes, const std::string& title);

}  // namespace vkt::striper
