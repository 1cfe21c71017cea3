// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/sensor_training.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "host/classify/preprocess.h"
#include "host/classify/svm_grid.h"

namespace vkt::fusion {
namespace {

// PCA to `pca` components (0: none), capped at the feature count and at training rows - 1.
classify::PcaChoice pca_choice(uint32_t pca, uint32_t dims, size_t rows) {
  classify::PcaChoice choice;
  if (pca > 0) choice.count = std::min<uint32_t>({pca, dims, uint32_t(rows - 1)});
  return choice;
}

// The rows of a sensor's training patches: features, true terrain, stretch and patch of each.
struct TrainingRows {
  std::vector<float> x;
  std::vector<int32_t> y, group, patch;
};

TrainingRows training_rows(const SensorFeatures& f, const std::vector<int32_t>& truth,
                           const std::vector<uint8_t>& test) {
  // Cross-validation groups: the run of one terrain (stretch) a training patch lies in, so that a
  // fold holds out whole stretches (neighbouring patches share speed, texture and nuisances).
  const std::vector<int32_t> run = stretch_ids(truth);
  TrainingRows t;
  for (size_t r = 0; r < f.rows(); ++r) {
    int32_t j = f.patch[r];
    if (j < 0 || size_t(j) >= truth.size() || test[j] || truth[j] < 0) continue;
    t.x.insert(t.x.end(), f.x.begin() + r * f.dims, f.x.begin() + (r + 1) * f.dims);
    t.y.push_back(truth[j]);
    t.group.push_back(run[j]);
    t.patch.push_back(j);
  }
  return t;
}

// Each row's fold for the held-out labels: its patch's position among its stretch's training
// patches, in `folds` contiguous blocks.
std::vector<uint32_t> row_folds(const TrainingRows& t, uint32_t folds) {
  const size_t n = t.y.size();
  std::map<int32_t, std::vector<int32_t>> run_patches;
  for (size_t i = 0; i < n; ++i) run_patches[t.group[i]].push_back(t.patch[i]);
  for (auto& [run, list] : run_patches) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<uint32_t> fold(n);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<int32_t>& list = run_patches[t.group[i]];
    size_t pos = size_t(std::lower_bound(list.begin(), list.end(), t.patch[i]) - list.begin());
    fold[i] = uint32_t(pos * folds / list.size());
  }
  return fold;
}

// The rows `held` classified by a normalisation, PCA and SVM fitted on the rows `fit` (at most
// grid.max_rows of them, every k-th, as the search): labels and rows x 4 probabilities.
SensorPrediction classify_held_out(const TrainingRows& t, uint32_t dims,
                                   const std::vector<size_t>& fit, const std::vector<size_t>& held,
                                   uint32_t pca, const classify::SvmParams& params,
                                   const classify::SvmGrid& grid) {
  size_t step = grid.max_rows > 0 ? (fit.size() + grid.max_rows - 1) / grid.max_rows : 1;
  std::vector<float> fx, hx;
  std::vector<int32_t> fy;
  for (size_t i = 0; i < fit.size(); i += step) {
    fx.insert(fx.end(), t.x.begin() + fit[i] * dims, t.x.begin() + (fit[i] + 1) * dims);
    fy.push_back(t.y[fit[i]]);
  }
  for (size_t i : held) hx.insert(hx.end(), t.x.begin() + i * dims, t.x.begin() + (i + 1) * dims);
  SensorPrediction p;
  if (std::all_of(fy.begin(), fy.end(), [&](int32_t v) { return v == fy[0]; })) {
    p.label.assign(held.size(), fy[0]);  // one terrain left to learn from: it is the answer
    p.probs.assign(held.size() * kTerrainCount, 0.0f);
    for (size_t i = 0; i < held.size(); ++i) p.probs[i * kTerrainCount + fy[0]] = 1.0f;
    return p;
  }
  classify::Preprocessor pre = classify::fit_preprocessor(
      fx, dims, {}, classify::Normalisation::MinMax, pca_choice(pca, dims, fy.size()));
  classify::SvmModel model = classify::svm_fit(pre.apply_cpu(fx), pre.out_dims, fy, params);
  terrain_probabilities(model, classify::svm_predict_cpu(model, pre.apply_cpu(hx)), p.label,
                        p.probs);
  return p;
}

// Held-out labels of the training patches, as the test patches are: of stretches the models
// have seen. Each stretch's (run's) training patches, in driving order, are cut into
// grid.folds contiguous blocks, block k of every stretch forming fold k (a patch's rows, e.g.
// the camera's frames, stay in its fold); each fold's rows are classified by a normalisation,
// PCA and SVM (the chosen C, gamma, with probabilities) fitted on the other folds' rows only,
// then the majority vote per patch as at test time. Patches without a held-out row get -1. (The
// grid search's folds hold out whole stretches; on seeds 11-14 that put LRF2 at 0.61 against
// 0.88 on the test patches.)
PatchLabels held_out_patch_labels(const TrainingRows& t, uint32_t dims, size_t patches,
                                  uint32_t pca, const classify::SvmParams& params,
                                  const classify::SvmGrid& grid) {
  const size_t n = t.y.size();
  const uint32_t used = std::max<uint32_t>(2, grid.folds);
  const std::vector<uint32_t> fold = row_folds(t, used);
  std::vector<int32_t> label(n, -1), row_patch(n, -1);
  std::vector<float> probs(n * kTerrainCount, 0.0f);
  for (uint32_t k = 0; k < used; ++k) {
    std::vector<size_t> fit, held;
    for (size_t i = 0; i < n; ++i) (fold[i] == k ? held : fit).push_back(i);
    if (held.empty() || fit.empty()) continue;
    SensorPrediction h = classify_held_out(t, dims, fit, held, pca, params, grid);
    for (size_t i = 0; i < held.size(); ++i) {
      label[held[i]] = h.label[i];
      row_patch[held[i]] = t.patch[held[i]];
      std::copy_n(h.probs.begin() + i * kTerrainCount, kTerrainCount,
                  probs.begin() + held[i] * kTerrainCount);
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (label[i] < 0) label[i] = 0, row_patch[i] = -1;  // not held out: ignored by the vote
  return majority_vote(row_patch, label, probs, patches, kTerrainCount);
}

void require_two_terrains(const std::vector<int32_t>& y, const char* name) {
  int classes_seen = 0;
  for (int k = 0; k < kTerrainCount; ++k) classes_seen += std::count(y.begin(), y.end(), k) > 0;
  if (classes_seen < 2)
    throw std::runtime_error(std::string(name) +
                             ": training patches hold fewer than two terrains (drive too short?)");
}

// C and gamma by the cross-validated grid search (config.svm_search; out gets its score and
// held-out confusion), else the configured ones.
classify::SvmParams search_svm_params(const std::vector<float>& train_p, uint32_t dims,
                                      const TrainingRows& t, const FuseConfig& config,
                                      Profiler* profiler, SensorOutcome& out) {
  classify::SvmParams params = config.svm;
  if (!config.svm_search) return params;
  Profiler::CpuScope scope(profiler, "svm_grid_search");
  classify::SvmGridResult g =
      classify::svm_grid_search(train_p, dims, t.y, t.group, config.grid, params);
  params.C = g.C;
  params.gamma = g.gamma;
  out.cv_score = g.score;
  for (size_t i = 0; i < g.cv_labels.size(); ++i)
    if (g.cv_labels[i] >= 0 && g.cv_labels[i] < kTerrainCount && g.cv_predicted[i] >= 0 &&
        g.cv_predicted[i] < kTerrainCount)
      ++out.cv_confusion[g.cv_labels[i]][g.cv_predicted[i]];
  return params;
}

}  // namespace

void terrain_probabilities(const classify::SvmModel& model, const classify::SvmPrediction& pred,
                           std::vector<int32_t>& label, std::vector<float>& probs) {
  const auto& labels = model.labels();
  size_t rows = labels.empty() ? 0 : pred.probabilities.size() / labels.size();
  probs.assign(rows * kTerrainCount, 0.0f);
  label.resize(rows);
  for (size_t r = 0; r < rows; ++r) {
    int best = 0;
    for (size_t c = 0; c < labels.size(); ++c)
      probs[r * kTerrainCount + labels[c]] = float(pred.probabilities[r * labels.size() + c]);
    for (int k = 1; k < kTerrainCount; ++k)
      if (probs[r * kTerrainCount + k] > probs[r * kTerrainCount + best]) best = k;
    label[r] = best;
  }
}

SensorPrediction train_sensor(int s, const SensorFeatures& f, const std::vector<int32_t>& truth,
                              const std::vector<uint8_t>& test, const FuseConfig& config,
                              Context* ctx, Profiler* profiler, SensorOutcome& out,
                              SensorModel& trained) {
  const char* name = sensor_key(s);
  const TrainingRows t = training_rows(f, truth, test);
  out.rows = f.rows();
  out.train_rows = t.y.size();
  out.dims_in = f.dims;
  require_two_terrains(t.y, name);
  classify::check_finite(f.x, f.dims, std::string(name) + " features");
  trained.pre = classify::fit_preprocessor(t.x, f.dims, {}, classify::Normalisation::MinMax,
                                           pca_choice(config.pca[s], f.dims, t.y.size()));
  const classify::Preprocessor& pre = trained.pre;
  out.dims_out = pre.out_dims;
  std::vector<float> train_p = pre.apply_cpu(t.x);
  classify::SvmParams params = search_svm_params(train_p, pre.out_dims, t, config, profiler, out);
  trained.svm = config.grouped_platt ? classify::svm_fit_grouped(train_p, pre.out_dims, t.y,
                                                                 t.group, params, config.grid.folds)
                                     : classify::svm_fit(train_p, pre.out_dims, t.y, params);
  out.C = params.C;
  out.gamma = trained.svm.gamma();
  const classify::SvmModel& model = trained.svm;
  std::vector<float> all_p =
      ctx ? classify::preprocess_vulkan(*ctx, pre, f.x, profiler) : pre.apply_cpu(f.x);
  classify::SvmPrediction pred = ctx ? classify::svm_predict_vulkan(*ctx, model, all_p, profiler)
                                     : classify::svm_predict_cpu(model, all_p);
  if (config.svm_search && config.choose_by_cv)
    out.cv_patches =
        held_out_patch_labels(t, f.dims, truth.size(), config.pca[s], params, config.grid);
  SensorPrediction p;
  terrain_probabilities(model, pred, p.label, p.probs);
  return p;
}

LabelWeights confusion_label_weights(const SensorOutcome& o, bool recall, double fallback) {
  LabelWeights w;
  w.fill(fallback);
  for (int l = 0; l < kTerrainCount; ++l) {
    uint64_t right = o.cv_confusion[l][l], total = 0;
    for (int k = 0; k < kTerrainCount; ++k)
      total += recall ? o.cv_confusion[l][k] : o.cv_confusion[k][l];
    if (total > 0) w[l] = reliability_weight(double(right) / double(total), kTerrainCount);
  }
  return w;
}

void set_configured_weights(SensorOutcome& o, FuseConfig::SensorWeights weights) {
  using SW = FuseConfig::SensorWeights;
  o.weight = weights == SW::Probability ? 1.0 : reliability_weight(o.cv_score, kTerrainCount);
  o.label_weight.fill(o.weight);
  if (weights == SW::ClassRecall || weights == SW::ClassPrecision)
    o.label_weight = confusion_label_weights(o, weights == SW::ClassRecall, o.weight);
}

}  // namespace vkt::fusion
