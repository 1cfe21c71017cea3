// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/fusion_choice.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "host/fusion/sensor_training.h"

namespace vkt::fusion {
namespace {

using Sensors = std::array<SensorOutcome, kSensorCount>;

// How a candidate's weights and costs come about: fixed, or fitted on held-out labels (so that
// its nested estimate refits them on the other folds).
enum class Fit { None, Confusion, HeldOut };

struct Candidate {
  std::string name;
  ChainWeights w;
  ChainCosts cost;
  Fit fit;
  bool alone;  // one sensor alone
};

// What the fitted candidates take from the held-out labels of some training patches: each
// sensor's confusion costs and the log-odds weight of its held-out patch accuracy.
struct HeldOutFit {
  ChainCosts confusion;
  ChainWeights held_out;
};

// The choice's inputs: the training patches' truth (-1 on test patches), which patches take part
// (truth >= 0 there) and their folds.
struct ChoiceData {
  const Sensors& sensor;
  const FuseResult& r;
  const FuseConfig& config;
  std::vector<int32_t> train_truth;
  std::vector<uint8_t> all;
  uint32_t folds;
  std::vector<int32_t> fold;
};

ChoiceData choice_data(const FuseConfig& config, const FuseResult& r) {
  ChoiceData d{r.sensor, r, config, r.truth, {}, std::max<uint32_t>(2, config.grid.folds), {}};
  for (size_t j = 0; j < d.train_truth.size(); ++j)
    if (r.test_mask[j]) d.train_truth[j] = -1;
  d.all.resize(d.train_truth.size());
  for (size_t j = 0; j < d.all.size(); ++j) d.all[j] = d.train_truth[j] >= 0;
  d.fold = training_patch_folds(r.truth, r.test_mask, d.folds);
  return d;
}

// The fit on the held-out labels of the training patches with use[j] set (all of them for the
// choice; all but one fold for its nested estimate).
HeldOutFit fit_held_out(const ChoiceData& d, const std::vector<uint8_t>& use) {
  const size_t n = d.train_truth.size();
  HeldOutFit f;
  for (int s = 0; s < kSensorCount; ++s) {
    const SensorOutcome& o = d.sensor[s];
    std::array<std::array<uint32_t, kTerrainCount>, kTerrainCount> m{};
    std::vector<int32_t> t(n, -1);
    for (size_t j = 0; j < n; ++j)
      if (use[j] && d.train_truth[j] >= 0) {
        t[j] = d.train_truth[j];
        if (o.cv_patches.label[j] >= 0) ++m[d.train_truth[j]][o.cv_patches.label[j]];
      }
    f.confusion[s] = confusion_costs(m, kTerrainCount);
    f.held_out[s].fill(reliability_weight(accuracy(t, o.cv_patches.label).average, kTerrainCount));
  }
  return f;
}

ChainWeights equal_weights() {
  ChainWeights w;
  for (LabelWeights& s : w) s.fill(1.0);
  return w;
}

// A fitted candidate's weights and costs from a fit (a fixed one keeps its own).
std::pair<ChainWeights, ChainCosts> refit(const Candidate& c, const HeldOutFit& f) {
  if (c.fit == Fit::Confusion) return {equal_weights(), f.confusion};
  if (c.fit == Fit::HeldOut) return {f.held_out, ChainCosts{}};
  return {c.w, c.cost};
}

std::vector<Candidate> candidates(const FuseConfig& config, const Sensors& sensor,
                                  const HeldOutFit& fit) {
  ChainWeights configured, precision;
  for (int s = 0; s < kSensorCount; ++s) {
    configured[s] = sensor[s].label_weight;
    precision[s] = confusion_label_weights(sensor[s], false,
                                           reliability_weight(sensor[s].cv_score, kTerrainCount));
  }
  const ChainWeights equal = equal_weights();
  const ChainCosts potts;
  using SW = FuseConfig::SensorWeights;
  std::vector<Candidate> c;
  c.push_back({"mrf-confusion", equal, fit.confusion, Fit::Confusion, false});
  c.push_back({"mrf", configured, potts, Fit::None, false});
  c.push_back({"mrf-held-out", fit.held_out, potts, Fit::HeldOut, false});
  if (config.sensor_weights != SW::Probability)
    c.push_back({"mrf-equal", equal, potts, Fit::None, false});
  if (config.sensor_weights != SW::ClassPrecision)
    c.push_back({"mrf-class-precision", precision, potts, Fit::None, false});
  for (int s = 0; s < kSensorCount; ++s) {
    ChainWeights alone{};
    alone[s].fill(kSoleSensorWeight);
    c.push_back({sensor_key(s), alone, potts, Fit::None, true});
  }
  return c;
}

// The chain MRF on the training patches alone (in driving order), each sensor's held-out patch
// labels with weights w[s] and costs cost[s]; its labels there (-1 on the test patches).
std::vector<int32_t> held_out_fusion_labels(const ChoiceData& d, const ChainWeights& w,
                                            const ChainCosts& cost) {
  std::vector<size_t> train;
  for (size_t j = 0; j < d.r.truth.size(); ++j)
    if (!d.r.test_mask[j] && d.r.truth[j] >= 0) train.push_back(j);
  std::array<PatchLabels, kSensorCount> seq;
  for (int s = 0; s < kSensorCount; ++s)
    for (size_t j : train) {
      seq[s].label.push_back(d.sensor[s].cv_patches.label[j]);
      seq[s].confidence.push_back(d.sensor[s].cv_patches.confidence[j]);
    }
  ChainMrf mrf = sensor_chain(seq, w, cost, d.config.icm_start);
  std::vector<int32_t> x =
      d.config.exact_mrf ? chain_mrf_exact(mrf).labels : chain_mrf_icm(mrf).labels;
  std::vector<int32_t> out(d.r.truth.size(), -1);
  for (size_t i = 0; i < train.size(); ++i) out[train[i]] = x[i];
  return out;
}

// Each fold's fit on the other folds' held-out labels (none where the fold has no training
// patch).
std::vector<std::optional<HeldOutFit>> fold_fits(const ChoiceData& d) {
  std::vector<std::optional<HeldOutFit>> fits(d.folds);
  for (uint32_t f = 0; f < d.folds; ++f) {
    std::vector<uint8_t> use(d.all.size(), 0);
    bool any = false;
    for (size_t j = 0; j < d.all.size(); ++j) {
      use[j] = d.all[j] && d.fold[j] != int32_t(f);
      any |= d.all[j] && d.fold[j] == int32_t(f);
    }
    if (any) fits[f] = fit_held_out(d, use);
  }
  return fits;
}

// A fitted candidate's nested labels: fold k's from the chain with weights and costs fitted on
// the other folds (a fixed candidate's are its in-sample labels).
std::vector<int32_t> nested_labels(const ChoiceData& d, const Candidate& c,
                                   const std::vector<int32_t>& in_sample,
                                   const std::vector<std::optional<HeldOutFit>>& fits) {
  std::vector<int32_t> nested = in_sample;
  if (c.fit == Fit::None) return nested;
  for (uint32_t f = 0; f < d.folds; ++f) {
    if (!fits[f]) continue;
    auto [w, cost] = refit(c, *fits[f]);
    std::vector<int32_t> x = held_out_fusion_labels(d, w, cost);
    for (size_t j = 0; j < nested.size(); ++j)
      if (d.all[j] && d.fold[j] == int32_t(f)) nested[j] = x[j];
  }
  return nested;
}

enum class Among { All, Fusion, Alone };

// The candidate of the highest score among `among` (ties: the earlier).
size_t best_of(const std::vector<Candidate>& c, const std::vector<double>& a, Among among) {
  size_t best = c.size();
  for (size_t k = 0; k < c.size(); ++k) {
    if ((among == Among::Fusion && c[k].alone) || (among == Among::Alone && !c[k].alone)) continue;
    if (best == c.size() || a[k] > a[best] + 1e-12) best = k;
  }
  return best;
}

// Every rule's pick from the in-sample and nested scores; r gets NestedSe's margin, its standard
// error (with stretches as units where uncertain) and the guard's condition.
std::array<size_t, kChoiceRuleCount> rule_picks(const ChoiceData& d,
                                                const std::vector<Candidate>& c,
                                                const std::vector<double>& acc_in,
                                                const std::vector<double>& acc_nested,
                                                const std::vector<std::vector<int32_t>>& nested,
                                                bool uncertain, FuseResult& r) {
  using Rule = FuseConfig::ChoiceRule;
  std::array<size_t, kChoiceRuleCount> pick{};
  pick[size_t(Rule::Argmax)] = best_of(c, acc_in, Among::All);
  pick[size_t(Rule::Nested)] = best_of(c, acc_nested, Among::All);
  const std::vector<int32_t> run = stretch_ids(r.truth);
  const size_t f = best_of(c, acc_nested, Among::Fusion), b = best_of(c, acc_nested, Among::Alone);
  const double margin = acc_nested[f] - acc_nested[b];
  const double se = paired_recall_se(d.train_truth, run, nested[f], nested[b], false);
  const double se_stretch = paired_recall_se(d.train_truth, run, nested[f], nested[b], true);
  pick[size_t(Rule::NestedSe)] = margin > d.config.se_factor * se + 1e-12 ? f : b;
  pick[size_t(Rule::Guarded)] = !uncertain
                                    ? pick[size_t(Rule::Nested)]
                                    : (margin > d.config.se_factor * se_stretch + 1e-12 ? f : b);
  r.fusion_margin = margin;
  r.fusion_margin_se = uncertain ? se_stretch : se;
  r.fusion_uncertain = uncertain;
  return pick;
}

}  // namespace

void choose_fusion(const FuseConfig& config, FuseResult& r, bool uncertain) {
  const ChoiceData d = choice_data(config, r);
  for (SensorOutcome& o : r.sensor)
    o.cv_patch_accuracy = accuracy(d.train_truth, o.cv_patches.label).average;
  const std::vector<Candidate> c = candidates(config, r.sensor, fit_held_out(d, d.all));
  // Each candidate's labels of the training patches: as fitted on all of them (in-sample for
  // the fitted kinds) and nested.
  const auto fits = fold_fits(d);
  std::vector<std::vector<int32_t>> nested(c.size());
  std::vector<double> acc_in(c.size()), acc_nested(c.size());
  for (size_t k = 0; k < c.size(); ++k) {
    std::vector<int32_t> in_sample = held_out_fusion_labels(d, c[k].w, c[k].cost);
    nested[k] = nested_labels(d, c[k], in_sample, fits);
    acc_in[k] = accuracy(d.train_truth, in_sample).average;
    acc_nested[k] = accuracy(d.train_truth, nested[k]).average;
  }
  r.rule_pick = rule_picks(d, c, acc_in, acc_nested, nested, uncertain, r);
  const bool use_nested = config.choice_rule != FuseConfig::ChoiceRule::Argmax;
  r.fusion_cv.clear();
  for (size_t k = 0; k < c.size(); ++k)
    r.fusion_cv.push_back({c[k].name, use_nested ? acc_nested[k] : acc_in[k], c[k].w, c[k].cost});
  const Candidate& best = c[r.rule_pick[size_t(config.choice_rule)]];
  for (int s = 0; s < kSensorCount; ++s) {
    r.sensor[s].label_weight = best.w[s];
    r.sensor[s].cost = best.cost[s];
  }
  r.fusion_choice = best.name;
}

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

}  // namespace vkt::fusion
