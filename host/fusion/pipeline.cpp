#include "host/fusion/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>

#include "host/classify/preprocess.h"
#include "host/classify/svm_grid.h"

namespace vkt::fusion {
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Predicted {
  std::vector<int32_t> label;
  std::vector<float> probs;  // rows x 4, terrain order
};

// Held-out labels of the training patches, as the test patches are: of stretches the models
// have seen. Each stretch's (run's) training patches, in driving order, are cut into
// grid.folds contiguous blocks, block k of every stretch forming fold k (a patch's rows, e.g.
// the camera's frames, stay in its fold); each fold's rows are classified by a normalisation,
// PCA and SVM (the chosen C, gamma, with probabilities) fitted on the other folds' rows only (at
// most grid.max_rows of them, every k-th, as the search), then the majority vote per patch as at
// test time. Patches without a held-out row get -1. (The grid search's folds hold out whole
// stretches; on seeds 11-14 that put LRF2 at 0.61 against 0.88 on the test patches.)
PatchLabels held_out_patch_labels(const std::vector<float>& x, uint32_t dims,
                                  const std::vector<int32_t>& y, const std::vector<int32_t>& group,
                                  const std::vector<int32_t>& patch, size_t patches, uint32_t pca,
                                  const classify::SvmParams& params,
                                  const classify::SvmGrid& grid) {
  const size_t n = y.size();
  const uint32_t used = std::max<uint32_t>(2, grid.folds);
  // Position of each training patch within its run's training patches, and their count.
  std::map<int32_t, std::vector<int32_t>> run_patches;
  for (size_t i = 0; i < n; ++i) run_patches[group[i]].push_back(patch[i]);
  for (auto& [run, list] : run_patches) {
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
  }
  std::vector<uint32_t> fold(n);
  for (size_t i = 0; i < n; ++i) {
    const std::vector<int32_t>& list = run_patches[group[i]];
    size_t pos = size_t(std::lower_bound(list.begin(), list.end(), patch[i]) - list.begin());
    fold[i] = uint32_t(pos * used / list.size());
  }
  std::vector<int32_t> label(n, -1), row_patch(n, -1);
  std::vector<float> probs(n * kTerrainCount, 0.0f);
  for (uint32_t k = 0; k < used; ++k) {
    std::vector<size_t> fit, held;
    for (size_t i = 0; i < n; ++i) (fold[i] == k ? held : fit).push_back(i);
    if (held.empty() || fit.empty()) continue;
    size_t step = grid.max_rows > 0 ? (fit.size() + grid.max_rows - 1) / grid.max_rows : 1;
    std::vector<float> fx, hx;
    std::vector<int32_t> fy;
    for (size_t i = 0; i < fit.size(); i += step) {
      fx.insert(fx.end(), x.begin() + fit[i] * dims, x.begin() + (fit[i] + 1) * dims);
      fy.push_back(y[fit[i]]);
    }
    for (size_t i : held) hx.insert(hx.end(), x.begin() + i * dims, x.begin() + (i + 1) * dims);
    std::vector<int32_t> hl;
    std::vector<float> hp;
    if (std::all_of(fy.begin(), fy.end(), [&](int32_t v) { return v == fy[0]; })) {
      hl.assign(held.size(), fy[0]);  // one terrain left to learn from: it is the answer
      hp.assign(held.size() * kTerrainCount, 0.0f);
      for (size_t i = 0; i < held.size(); ++i) hp[i * kTerrainCount + fy[0]] = 1.0f;
    } else {
      classify::PcaChoice choice;
      if (pca > 0) choice.count = std::min<uint32_t>({pca, dims, uint32_t(fy.size() - 1)});
      classify::Preprocessor pre =
          classify::fit_preprocessor(fx, dims, {}, classify::Normalisation::MinMax, choice);
      classify::SvmModel model = classify::svm_fit(pre.apply_cpu(fx), pre.out_dims, fy, params);
      terrain_probabilities(model, classify::svm_predict_cpu(model, pre.apply_cpu(hx)), hl, hp);
    }
    for (size_t i = 0; i < held.size(); ++i) {
      label[held[i]] = hl[i];
      row_patch[held[i]] = patch[held[i]];
      std::copy_n(hp.begin() + i * kTerrainCount, kTerrainCount,
                  probs.begin() + held[i] * kTerrainCount);
    }
  }
  for (size_t i = 0; i < n; ++i)
    if (label[i] < 0) label[i] = 0, row_patch[i] = -1;  // not held out: ignored by the vote
  return majority_vote(row_patch, label, probs, patches, kTerrainCount);
}

// The chain MRF on the training patches alone (in driving order), each sensor's held-out patch
// labels scaled by w[s] with costs cost[s]; its labels there (-1 on the test patches).
std::vector<int32_t> held_out_fusion_labels(const std::array<SensorOutcome, kSensorCount>& sensor,
                                            const std::vector<int32_t>& truth,
                                            const std::vector<uint8_t>& test, const ChainWeights& w,
                                            const ChainCosts& cost, bool exact,
                                            ChainMrf::Start start) {
  std::vector<size_t> train;
  for (size_t j = 0; j < truth.size(); ++j)
    if (!test[j] && truth[j] >= 0) train.push_back(j);
  std::array<PatchLabels, kSensorCount> seq;
  for (int s = 0; s < kSensorCount; ++s)
    for (size_t j : train) {
      seq[s].label.push_back(sensor[s].cv_patches.label[j]);
      seq[s].confidence.push_back(sensor[s].cv_patches.confidence[j]);
    }
  ChainMrf mrf = sensor_chain(seq, w, cost, start);
  std::vector<int32_t> x = exact ? chain_mrf_exact(mrf).labels : chain_mrf_icm(mrf).labels;
  std::vector<int32_t> out(truth.size(), -1);
  for (size_t i = 0; i < train.size(); ++i) out[train[i]] = x[i];
  return out;
}

// The fold of each training patch (-1: test patch or no truth), as held_out_patch_labels cuts
// them: every stretch's training patches in `folds` contiguous blocks, block k of each in fold k.
std::vector<int32_t> training_patch_folds(const std::vector<int32_t>& truth,
                                          const std::vector<uint8_t>& test, uint32_t folds) {
  std::vector<int32_t> fold(truth.size(), -1);
  for (size_t a = 0; a < truth.size();) {
    size_t b = a + 1;
    while (b < truth.size() && truth[b] == truth[a]) ++b;
    std::vector<size_t> list;
    for (size_t j = a; j < b; ++j)
      if (!test[j] && truth[j] >= 0) list.push_back(j);
    for (size_t i = 0; i < list.size(); ++i) fold[list[i]] = int32_t(i * folds / list.size());
    a = b;
  }
  return fold;
}

Predicted classify_rows(const SensorFeatures& f, const std::vector<int32_t>& truth,
                        const std::vector<uint8_t>& test, uint32_t pca, const FuseConfig& config,
                        Context* ctx, Profiler* profiler, SensorOutcome& out, SensorModel& trained,
                        const char* name) {
  std::vector<float> train_x;
  // Cross-validation groups: the run of one terrain (stretch) a training patch lies in, so that a
  // fold holds out whole stretches (neighbouring patches share speed, texture and nuisances).
  std::vector<int32_t> run(truth.size(), 0);
  for (size_t j = 1; j < truth.size(); ++j) run[j] = run[j - 1] + (truth[j] != truth[j - 1]);
  std::vector<int32_t> train_y, train_group, train_patch;
  for (size_t r = 0; r < f.rows(); ++r) {
    int32_t j = f.patch[r];
    if (j < 0 || size_t(j) >= truth.size() || test[j] || truth[j] < 0) continue;
    train_x.insert(train_x.end(), f.x.begin() + r * f.dims, f.x.begin() + (r + 1) * f.dims);
    train_y.push_back(truth[j]);
    train_group.push_back(run[j]);
    train_patch.push_back(j);
  }
  out.rows = f.rows();
  out.train_rows = train_y.size();
  out.dims_in = f.dims;
  int classes_seen = 0;
  for (int k = 0; k < kTerrainCount; ++k)
    classes_seen += std::count(train_y.begin(), train_y.end(), k) > 0;
  if (classes_seen < 2)
    throw std::runtime_error(std::string(name) +
                             ": training patches hold fewer than two terrains (drive too short?)");
  classify::PcaChoice choice;
  if (pca > 0) choice.count = std::min<uint32_t>({pca, f.dims, uint32_t(train_y.size() - 1)});
  classify::check_finite(f.x, f.dims, std::string(name) + " features");
  trained.pre =
      classify::fit_preprocessor(train_x, f.dims, {}, classify::Normalisation::MinMax, choice);
  const classify::Preprocessor& pre = trained.pre;
  out.dims_out = pre.out_dims;
  std::vector<float> train_p = pre.apply_cpu(train_x);
  classify::SvmParams params = config.svm;
  if (config.svm_search) {
    Profiler::CpuScope scope(profiler, "svm_grid_search");
    classify::SvmGridResult g =
        classify::svm_grid_search(train_p, pre.out_dims, train_y, train_group, config.grid, params);
    params.C = g.C;
    params.gamma = g.gamma;
    out.cv_score = g.score;
    for (size_t i = 0; i < g.cv_labels.size(); ++i)
      if (g.cv_labels[i] >= 0 && g.cv_labels[i] < kTerrainCount && g.cv_predicted[i] >= 0 &&
          g.cv_predicted[i] < kTerrainCount)
        ++out.cv_confusion[g.cv_labels[i]][g.cv_predicted[i]];
  }
  trained.svm = config.grouped_platt
                    ? classify::svm_fit_grouped(train_p, pre.out_dims, train_y, train_group, params,
                                                config.grid.folds)
                    : classify::svm_fit(train_p, pre.out_dims, train_y, params);
  out.C = params.C;
  out.gamma = trained.svm.gamma();
  const classify::SvmModel& model = trained.svm;
  std::vector<float> all_p =
      ctx ? classify::preprocess_vulkan(*ctx, pre, f.x, profiler) : pre.apply_cpu(f.x);
  classify::SvmPrediction pred = ctx ? classify::svm_predict_vulkan(*ctx, model, all_p, profiler)
                                     : classify::svm_predict_cpu(model, all_p);
  if (config.svm_search && config.choose_by_cv)
    out.cv_patches = held_out_patch_labels(train_x, f.dims, train_y, train_group, train_patch,
                                           truth.size(), pca, params, config.grid);
  Predicted p;
  terrain_probabilities(model, pred, p.label, p.probs);
  return p;
}

// The standard error of the difference in mean per-terrain recall between two label sets on the
// patches with truth >= 0 (run: each patch's stretch id), paired by patch: d_j = [a_j right] - [b_j
// right]. by_stretch false: patches as independent units, per terrain the sample variance of d over
// its n_t patches / n_t (a terrain of one patch counts 1). by_stretch true (cluster-robust,
// stretches as the units: the patches of one stretch share its speed, texture and nuisances): per
// terrain with K >= 2 stretches, K / (K - 1) sum_k (D_k - n_k dbar)^2 / N^2 (D_k, n_k: stretch k's
// sum of d and patch count, N = sum n_k); a terrain in one stretch counts 1 (no evidence beyond
// that stretch). Var = sum_t var_t / T^2 over the T terrains present.
double paired_recall_se(const std::vector<int32_t>& truth, const std::vector<int32_t>& run,
                        const std::vector<int32_t>& a, const std::vector<int32_t>& b,
                        bool by_stretch) {
  struct Unit {
    double d = 0;
    size_t n = 0;
  };
  std::array<std::vector<Unit>, kTerrainCount> units;
  std::array<int32_t, kTerrainCount> last_run;
  last_run.fill(-1);
  for (size_t j = 0; j < truth.size(); ++j) {
    int32_t t = truth[j];
    if (t < 0 || t >= kTerrainCount) continue;
    if (!by_stretch || units[t].empty() || run[j] != last_run[t]) units[t].push_back({});
    units[t].back().d += double(a[j] == t) - double(b[j] == t);
    ++units[t].back().n;
    last_run[t] = run[j];
  }
  double var = 0;
  int present = 0;
  for (int t = 0; t < kTerrainCount; ++t) {
    const std::vector<Unit>& u = units[t];
    if (u.empty()) continue;
    ++present;
    const size_t K = u.size();
    if (K < 2) {
      var += 1.0;
      continue;
    }
    double D = 0, N = 0;
    for (const Unit& x : u) D += x.d, N += double(x.n);
    double mean = D / N, ss = 0;
    for (const Unit& x : u) ss += (x.d - double(x.n) * mean) * (x.d - double(x.n) * mean);
    var += double(K) / double(K - 1) * ss / (N * N);
  }
  return present ? std::sqrt(var) / present : 0.0;
}

// FuseConfig::choose_by_cv: sets every sensor's label_weight and cost to the candidate the
// configured choice_rule picks; r.choice_rules gets every rule's pick (applied by run_fusion).
struct CvChoice {
  using Weights = ChainWeights;
  using Costs = ChainCosts;
  std::vector<std::string> names;
  std::vector<Weights> w;
  std::vector<Costs> cost;
  std::array<size_t, 4> pick{};  // per ChoiceRule
};

// The chain MRF over every patch (in driving order), each sensor's patch labels scaled by w[s]
// with costs cost[s]: the fused labels of run_fusion and of each choice rule's comparison.
ChainMrfResult fuse_all_patches(const std::array<SensorOutcome, kSensorCount>& sensor,
                                const CvChoice::Weights& w, const CvChoice::Costs& cost,
                                const FuseConfig& config) {
  std::array<PatchLabels, kSensorCount> labels;
  for (int s = 0; s < kSensorCount; ++s) labels[s] = sensor[s].patches;
  ChainMrf mrf = sensor_chain(labels, w, cost, config.icm_start);
  return config.exact_mrf ? chain_mrf_exact(mrf) : chain_mrf_icm(mrf);
}

CvChoice choose_weights_by_cv(const FuseConfig& config, FuseResult& r, bool uncertain) {
  using Weights = CvChoice::Weights;
  using Costs = CvChoice::Costs;
  std::vector<int32_t> train_truth(r.truth);
  for (size_t j = 0; j < train_truth.size(); ++j)
    if (r.test_mask[j]) train_truth[j] = -1;
  const size_t n = train_truth.size();
  // The candidates' weights and costs fitted on the held-out labels of the training patches
  // with use[j] set (all of them for the choice; all but one fold for its nested estimate).
  auto fit_confusion = [&](const std::vector<uint8_t>& use, Costs& confusion, Weights& held_out) {
    for (int s = 0; s < kSensorCount; ++s) {
      const SensorOutcome& o = r.sensor[s];
      std::array<std::array<uint32_t, kTerrainCount>, kTerrainCount> m{};
      std::vector<int32_t> t(n, -1);
      for (size_t j = 0; j < n; ++j)
        if (use[j] && train_truth[j] >= 0) {
          t[j] = train_truth[j];
          if (o.cv_patches.label[j] >= 0) ++m[train_truth[j]][o.cv_patches.label[j]];
        }
      confusion[s] = confusion_costs(m, kTerrainCount);
      held_out[s].fill(reliability_weight(accuracy(t, o.cv_patches.label).average, kTerrainCount));
    }
  };
  Weights configured, equal, precision, held_out;
  Costs potts, confusion;
  std::vector<uint8_t> all(n, 0);
  for (size_t j = 0; j < n; ++j) all[j] = train_truth[j] >= 0;
  fit_confusion(all, confusion, held_out);
  for (int s = 0; s < kSensorCount; ++s) {
    SensorOutcome& o = r.sensor[s];
    o.cv_patch_accuracy = accuracy(train_truth, o.cv_patches.label).average;
    configured[s] = o.label_weight;
    equal[s].fill(1.0);
    precision[s].fill(reliability_weight(o.cv_score, kTerrainCount));
    for (int l = 0; l < kTerrainCount; ++l) {
      uint64_t right = o.cv_confusion[l][l], total = 0;
      for (int k = 0; k < kTerrainCount; ++k) total += o.cv_confusion[k][l];
      if (total > 0)
        precision[s][l] = reliability_weight(double(right) / double(total), kTerrainCount);
    }
  }
  // Candidates: 0 kind fitted on the held-out confusion (nested estimate refits it), 1 fixed.
  enum Fit { None, Confusion, HeldOut };
  struct Candidate {
    std::string name;
    Weights w;
    Costs cost;
    Fit fit;
    bool alone;
  };
  std::vector<Candidate> c;
  using SW = FuseConfig::SensorWeights;
  c.push_back({"mrf-confusion", equal, confusion, Confusion, false});
  c.push_back({"mrf", configured, potts, None, false});
  c.push_back({"mrf-held-out", held_out, potts, HeldOut, false});
  if (config.sensor_weights != SW::Probability)
    c.push_back({"mrf-equal", equal, potts, None, false});
  if (config.sensor_weights != SW::ClassPrecision)
    c.push_back({"mrf-class-precision", precision, potts, None, false});
  for (int s = 0; s < kSensorCount; ++s) {
    Weights alone{};
    alone[s].fill(kSoleSensorWeight);
    c.push_back({sensor_key(s), alone, potts, None, true});
  }
  // Each candidate's labels of the training patches: as fitted on all of them (in-sample for
  // the fitted kinds) and nested (fold k's labels from the chain with weights and costs fitted
  // on the other folds' held-out labels; the same as in-sample for the fixed kinds).
  const uint32_t folds = std::max<uint32_t>(2, config.grid.folds);
  std::vector<int32_t> fold = training_patch_folds(r.truth, r.test_mask, folds);
  std::vector<std::vector<int32_t>> in_sample(c.size()), nested(c.size());
  std::vector<double> acc_in(c.size()), acc_nested(c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    in_sample[k] = held_out_fusion_labels(r.sensor, r.truth, r.test_mask, c[k].w, c[k].cost,
                                          config.exact_mrf, config.icm_start);
    nested[k] = in_sample[k];
    if (c[k].fit != None) {
      for (uint32_t f = 0; f < folds; ++f) {
        std::vector<uint8_t> use(n, 0);
        bool any = false;
        for (size_t j = 0; j < n; ++j) {
          use[j] = all[j] && fold[j] != int32_t(f);
          any |= all[j] && fold[j] == int32_t(f);
        }
        if (!any) continue;
        Costs fc;
        Weights fw;
        fit_confusion(use, fc, fw);
        std::vector<int32_t> x =
            c[k].fit == Confusion
                ? held_out_fusion_labels(r.sensor, r.truth, r.test_mask, equal, fc,
                                         config.exact_mrf, config.icm_start)
                : held_out_fusion_labels(r.sensor, r.truth, r.test_mask, fw, potts,
                                         config.exact_mrf, config.icm_start);
        for (size_t j = 0; j < n; ++j)
          if (all[j] && fold[j] == int32_t(f)) nested[k][j] = x[j];
      }
    }
    acc_in[k] = accuracy(train_truth, in_sample[k]).average;
    acc_nested[k] = accuracy(train_truth, nested[k]).average;
  }
  auto argmax = [&](const std::vector<double>& a, int which) {  // which: 0 all, 1 fusion, 2 alone
    size_t best = c.size();
    for (size_t k = 0; k < c.size(); ++k) {
      if ((which == 1 && c[k].alone) || (which == 2 && !c[k].alone)) continue;
      if (best == c.size() || a[k] > a[best] + 1e-12) best = k;
    }
    return best;
  };
  CvChoice out;
  out.pick[size_t(FuseConfig::ChoiceRule::Argmax)] = argmax(acc_in, 0);
  out.pick[size_t(FuseConfig::ChoiceRule::Nested)] = argmax(acc_nested, 0);
  {
    std::vector<int32_t> run(n, 0);
    for (size_t j = 1; j < n; ++j) run[j] = run[j - 1] + (r.truth[j] != r.truth[j - 1]);
    const size_t f = argmax(acc_nested, 1), b = argmax(acc_nested, 2);
    const double margin = acc_nested[f] - acc_nested[b];
    const double se = paired_recall_se(train_truth, run, nested[f], nested[b], false);
    const double se_stretch = paired_recall_se(train_truth, run, nested[f], nested[b], true);
    out.pick[size_t(FuseConfig::ChoiceRule::NestedSe)] =
        margin > config.se_factor * se + 1e-12 ? f : b;
    out.pick[size_t(FuseConfig::ChoiceRule::Guarded)] =
        !uncertain ? out.pick[size_t(FuseConfig::ChoiceRule::Nested)]
                   : (margin > config.se_factor * se_stretch + 1e-12 ? f : b);
    r.fusion_margin = margin;
    r.fusion_margin_se = uncertain ? se_stretch : se;
    r.fusion_uncertain = uncertain;
  }
  const bool use_nested = config.choice_rule != FuseConfig::ChoiceRule::Argmax;
  for (size_t k = 0; k < c.size(); ++k) {
    r.fusion_cv.push_back({c[k].name, use_nested ? acc_nested[k] : acc_in[k]});
    out.names.push_back(c[k].name);
    out.w.push_back(c[k].w);
    out.cost.push_back(c[k].cost);
  }
  size_t best = out.pick[size_t(config.choice_rule)];
  for (int s = 0; s < kSensorCount; ++s) {
    r.sensor[s].label_weight = c[best].w[s];
    r.sensor[s].cost = c[best].cost[s];
  }
  r.fusion_choice = c[best].name;
  return out;
}

}  // namespace

const char* choice_rule_name(FuseConfig::ChoiceRule rule) {
  switch (rule) {
    case FuseConfig::ChoiceRule::Argmax: return "argmax";
    case FuseConfig::ChoiceRule::Nested: return "nested";
    case FuseConfig::ChoiceRule::NestedSe: return "nested-se";
    case FuseConfig::ChoiceRule::Guarded: return "guarded";
  }
  return "?";
}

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

std::vector<uint8_t> test_mask_for(const std::vector<int32_t>& truth, double train_fraction,
                                   TrainSplit split) {
  if (!(train_fraction > 0 && train_fraction < 1))
    throw std::invalid_argument("--train-fraction must be in (0, 1)");
  std::array<size_t, kTerrainCount> total{}, used{};
  for (int32_t t : truth)
    if (t >= 0) ++total[t];
  std::vector<uint8_t> test(truth.size(), 1);
  auto take = [&](size_t j) {
    test[j] = 0;
    ++used[truth[j]];
  };
  if (split == TrainSplit::Run) {
    for (size_t a = 0; a < truth.size();) {
      size_t b = a + 1;
      while (b < truth.size() && truth[b] == truth[a]) ++b;
      if (truth[a] >= 0 && b - a >= 2) {  // a run of one patch stays a test patch
        size_t want = std::min(
            b - a - 1, std::max<size_t>(1, size_t(std::ceil(train_fraction * double(b - a)))));
        for (size_t j = a; j < a + want; ++j) take(j);
      }
      a = b;
    }
  }
  // Terrain split, and the top-up to 2 training patches per terrain for the run split.
  for (size_t j = 0; j < truth.size(); ++j) {
    int32_t t = truth[j];
    if (t < 0 || !test[j]) continue;
    size_t want = std::max<size_t>(
        2, split == TrainSplit::Terrain ? size_t(std::ceil(train_fraction * double(total[t]))) : 0);
    if (used[t] < want && used[t] + 1 < total[t]) take(j);  // keep at least one test patch
  }
  return test;
}

std::string too_few_patches_warning(const std::vector<int32_t>& truth,
                                    const std::vector<uint8_t>& test_mask, size_t min_patches) {
  if (truth.size() != test_mask.size())
    throw std::invalid_argument("too_few_patches_warning: truth and test mask differ in length");
  std::array<size_t, kTerrainCount> patches{}, stretches{};
  std::array<bool, kTerrainCount> present{};
  for (size_t j = 0; j < truth.size(); ++j) {
    int32_t t = truth[j];
    if (t < 0 || t >= kTerrainCount) continue;
    present[t] = true;
    if (test_mask[j]) continue;
    ++patches[t];
    // A new stretch's training patches: the first training patch after another terrain.
    bool same_run = false;
    for (size_t i = j; i-- > 0 && truth[i] == t;)
      if (!test_mask[i]) {
        same_run = true;
        break;
      }
    stretches[t] += !same_run;
  }
  std::string list;
  for (int t = 0; t < kTerrainCount; ++t) {
    if (!present[t] || (patches[t] >= min_patches && stretches[t] >= 2)) continue;
    list += std::string(list.empty() ? "" : ", ") + terrain_name(t) + " " +
            std::to_string(patches[t]) + " in " + std::to_string(stretches[t]) +
            (stretches[t] == 1 ? " stretch" : " stretches");
  }
  if (list.empty()) return {};
  return "few training patches (" + list + "; want >= " + std::to_string(min_patches) +
         " in >= 2 stretches each): held-out estimates are uncertain; drive longer (--minutes) or "
         "raise --train-fraction";
}

FuseResult run_fusion(const DriveLog& log, const FuseConfig& config, Context* ctx,
                      Profiler* profiler) {
  if (config.sensor_weights != FuseConfig::SensorWeights::Probability && !config.svm_search)
    throw std::invalid_argument(
        "sensor weights other than 'probability' need the grid search's cross-validated scores: "
        "drop "
        "--no-svm-search or use --sensor-weights probability");
  DriveFeatures f = extract_features(log, config.features, ctx, profiler);
  FuseResult r;
  r.patches = f.patches;
  r.truth = f.truth;
  r.test_mask = test_mask_for(f.truth, config.train_fraction, config.split);
  std::array<Predicted, kSensorCount> pred;
  r.models = std::make_shared<TrainedModels>();
  for (int s = 0; s < kSensorCount; ++s) {
    auto t0 = Clock::now();
    pred[s] = classify_rows(f.sensor[s], r.truth, r.test_mask, config.pca[s], config, ctx, profiler,
                            r.sensor[s], (*r.models)[s], sensor_key(s));
    r.sensor[s].classify_ms = ms_since(t0);
    r.sensor[s].feature_ms = f.feature_ms[s];
  }
  auto t0 = Clock::now();
  for (int s = 0; s < kSensorCount; ++s)
    r.sensor[s].patches =
        majority_vote(f.sensor[s].patch, pred[s].label, pred[s].probs, r.patches, kTerrainCount);
  using SW = FuseConfig::SensorWeights;
  for (int s = 0; s < kSensorCount; ++s) {
    SensorOutcome& o = r.sensor[s];
    double w = config.sensor_weights == SW::Probability
                   ? 1.0
                   : reliability_weight(o.cv_score, kTerrainCount);
    o.weight = w;
    o.label_weight.fill(w);
    if (config.sensor_weights == SW::ClassRecall || config.sensor_weights == SW::ClassPrecision)
      for (int l = 0; l < kTerrainCount; ++l) {
        uint64_t right = o.cv_confusion[l][l], total = 0;
        for (int k = 0; k < kTerrainCount; ++k)
          total += config.sensor_weights == SW::ClassRecall ? o.cv_confusion[l][k]
                                                            : o.cv_confusion[k][l];
        if (total > 0)
          o.label_weight[l] = reliability_weight(double(right) / double(total), kTerrainCount);
      }
  }
  r.warnings.clear();
  if (std::string w = too_few_patches_warning(r.truth, r.test_mask, config.min_train_patches);
      !w.empty())
    r.warnings.push_back(w);
  CvChoice cv;
  // The guarded choice's condition: a terrain whose training patches lie in one stretch (the
  // warning's stretch condition alone: min_patches 0).
  if (config.svm_search && config.choose_by_cv)
    cv = choose_weights_by_cv(config, r, !too_few_patches_warning(r.truth, r.test_mask, 0).empty());
  for (int s = 0; s < kSensorCount; ++s) {
    (*r.models)[s].weight = r.sensor[s].label_weight;
    (*r.models)[s].cost = r.sensor[s].cost;
    (*r.models)[s].icm_start = config.icm_start;
  }
  CvChoice::Weights used_w;
  CvChoice::Costs used_cost;
  for (int s = 0; s < kSensorCount; ++s) {
    used_w[s] = r.sensor[s].label_weight;
    used_cost[s] = r.sensor[s].cost;
  }
  r.mrf = fuse_all_patches(r.sensor, used_w, used_cost, config);
  // Every choice rule's pick and its fused accuracy on the test patches (a comparison; the
  // labels above are the configured rule's).
  const size_t rules = cv.names.empty() ? 0 : cv.pick.size();
  for (size_t k = 0; k < rules; ++k) {
    const size_t c = cv.pick[k];
    std::vector<int32_t> x = fuse_all_patches(r.sensor, cv.w[c], cv.cost[c], config).labels;
    r.choice_rules.push_back({choice_rule_name(FuseConfig::ChoiceRule(k)), cv.names[c],
                              accuracy(r.truth, x, r.test_mask).average});
  }
  // The four sensors' plain vote per patch, for comparison.
  std::vector<int32_t> vp, vl;
  std::vector<float> vprob;
  for (size_t j = 0; j < r.patches; ++j)
    for (int s = 0; s < kSensorCount; ++s) {
      int32_t l = r.sensor[s].patches.label[j];
      if (l < 0) continue;
      vp.push_back(int32_t(j));
      vl.push_back(l);
      for (int k = 0; k < kTerrainCount; ++k)
        vprob.push_back(k == l ? r.sensor[s].patches.confidence[j] : 0.0f);
    }
  PatchLabels vote = majority_vote(vp, vl, vprob, r.patches, kTerrainCount);
  r.fusion_ms = ms_since(t0);
  for (int s = 0; s < kSensorCount; ++s)
    r.sensor[s].accuracy = accuracy(r.truth, r.sensor[s].patches.label, r.test_mask);
  r.fused = accuracy(r.truth, r.mrf.labels, r.test_mask);
  r.vote = accuracy(r.truth, vote.label, r.test_mask);
  return r;
}

}  // namespace vkt::fusion
