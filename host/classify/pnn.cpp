// SPDX-License-Identifier: Apache-2.0
#include "host/classify/pnn.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace vkt::classify {

namespace {
constexpr double kLog2Pi = 1.8378770664093454835606594728112;

uint32_t class_index(const PnnModel& m, int32_t label) {
  auto it = std::lower_bound(m.labels.begin(), m.labels.end(), label);
  if (it == m.labels.end() || *it != label)
    throw std::invalid_argument("label " + std::to_string(label) + " was not seen at fit");
  return uint32_t(it - m.labels.begin());
}

void check_groups(const std::vector<uint32_t>& groups, const std::vector<double>& sigma,
                  uint32_t dims) {
  if (std::accumulate(groups.begin(), groups.end(), 0u) != dims)
    throw std::invalid_argument("PNN: feature groups do not sum to " + std::to_string(dims));
  if (sigma.size() != groups.size())
    throw std::invalid_argument("PNN: need one sigma per feature group (" +
                                std::to_string(groups.size()) + "), got " +
                                std::to_string(sigma.size()));
  for (double s : sigma)
    if (!(s > 0) || !std::isfinite(s)) throw std::invalid_argument("PNN: sigma must be positive");
}
}  // namespace

PnnModel pnn_fit(std::span<const float> x, uint32_t dims, std::span<const int32_t> labels,
                 std::vector<uint32_t> groups, std::vector<double> sigma,
                 std::vector<double> priors) {
  if (dims == 0 || dims > kMaxDims)
    throw std::invalid_argument("PNN: dimension must be 1.." + std::to_string(kMaxDims));
  if (labels.empty()) throw std::invalid_argument("PNN: no training samples");
  if (x.size() != labels.size() * dims)
    throw std::invalid_argument("PNN: " + std::to_string(labels.size()) + " labels for " +
                                std::to_string(x.size() / dims) + " training rows");
  if (groups.empty()) groups = {dims};
  check_groups(groups, sigma, dims);
  PnnModel m;
  m.groups = groups;
  m.sigma = sigma;
  m.labels.assign(labels.begin(), labels.end());
  std::sort(m.labels.begin(), m.labels.end());
  m.labels.erase(std::unique(m.labels.begin(), m.labels.end()), m.labels.end());
  const uint32_t C = m.classes();
  std::vector<std::vector<uint32_t>> rows(C);
  for (uint32_t i = 0; i < labels.size(); ++i) rows[class_index(m, labels[i])].push_back(i);
  m.refs.dims = dims;
  m.refs.block_start = {0};
  for (uint32_t c = 0; c < C; ++c) {
    for (uint32_t i : rows[c])
      m.refs.data.insert(m.refs.data.end(), &x[size_t(i) * dims], &x[size_t(i) * dims] + dims);
    m.refs.block_start.push_back(uint32_t(m.refs.data.size() / dims));
  }
  if (priors.empty()) {
    for (uint32_t c = 0; c < C; ++c)
      priors.push_back(double(rows[c].size()) / double(labels.size()));
  }
  if (priors.size() != C)
    throw std::invalid_argument("PNN: " + std::to_string(priors.size()) + " priors for " +
                                std::to_string(C) + " classes");
  double total = 0;
  for (double p : priors) {
    if (!(p > 0) || !std::isfinite(p)) throw std::invalid_argument("PNN: priors must be positive");
    total += p;
  }
  for (double& p : priors) p /= total;
  m.priors = priors;
  return m;
}

std::vector<float> pnn_scale(const std::vector<uint32_t>& groups,
                             const std::vector<double>& sigma) {
  std::vector<float> s;
  for (size_t g = 0; g < groups.size(); ++g)
    s.insert(s.end(), groups[g], float(1.0 / (std::sqrt(2.0) * sigma[g])));
  return s;
}

PnnPrediction pnn_from_log_sums(const PnnModel& m, std::span<const double> log_sums) {
  const uint32_t C = m.classes();
  const size_t n = log_sums.size() / C;
  double log_norm = -0.5 * double(m.dims()) * kLog2Pi;
  for (size_t g = 0; g < m.groups.size(); ++g)
    log_norm -= double(m.groups[g]) * std::log(m.sigma[g]);
  PnnPrediction p;
  p.posteriors.resize(n * C);
  p.log_density.resize(n * C);
  p.labels.resize(n);
  std::vector<double> log_post(C);
  for (size_t i = 0; i < n; ++i) {
    double top = -std::numeric_limits<double>::infinity();
    for (uint32_t c = 0; c < C; ++c) {
      double count = double(m.refs.block_start[c + 1] - m.refs.block_start[c]);
      double log_f = log_sums[i * C + c] - std::log(count) + log_norm;
      p.log_density[i * C + c] = log_f;
      log_post[c] = std::log(m.priors[c]) + log_f;
      top = std::max(top, log_post[c]);
    }
    double z = 0;
    for (uint32_t c = 0; c < C; ++c) z += std::exp(log_post[c] - top);
    uint32_t best = 0;
    for (uint32_t c = 0; c < C; ++c) {
      p.posteriors[i * C + c] = float(std::exp(log_post[c] - top) / z);
      if (log_post[c] > log_post[best]) best = c;
    }
    p.labels[i] = m.labels[best];
  }
  return p;
}

PnnPrediction pnn_predict_cpu(const PnnModel& m, std::span<const float> x) {
  if (x.size() % m.dims()) throw std::invalid_argument("PNN: input is not rows x model columns");
  auto sums = kernel_distance_cpu(x, m.refs, pnn_scale(m.groups, m.sigma), KernelMode::LogSum);
  return pnn_from_log_sums(m, sums);
}

PnnPrediction pnn_predict_vulkan(Context& ctx, const PnnModel& m, std::span<const float> x,
                                 Profiler* profiler) {
  if (x.size() % m.dims()) throw std::invalid_argument("PNN: input is not rows x model columns");
  auto sums = kernel_distance_vulkan(ctx, x, m.refs, pnn_scale(m.groups, m.sigma),
                                     KernelMode::LogSum, DistanceForm::Direct, profiler);
  return pnn_from_log_sums(m, std::vector<double>(sums.begin(), sums.end()));
}

namespace {

struct Score {
  double accuracy = -1, mean_log_posterior = -std::numeric_limits<double>::infinity();
  bool better_than(const Score& o) const {
    return accuracy > o.accuracy ||
           (accuracy == o.accuracy && mean_log_posterior > o.mean_log_posterior);
  }
};

Score score(const PnnModel& m, std::span<const double> log_sums, std::span<const int32_t> yv) {
  PnnPrediction p = pnn_from_log_sums(m, log_sums);
  Score s{0, 0};
  for (size_t i = 0; i < yv.size(); ++i) {
    s.accuracy += p.labels[i] == yv[i];
    double post = p.posteriors[i * m.classes() + class_index(m, yv[i])];
    s.mean_log_posterior += std::log(std::max(double(post), 1e-30));
  }
  s.accuracy /= double(yv.size());
  s.mean_log_posterior /= double(yv.size());
  return s;
}

// Evaluates every candidate sigma vector; returns the log sums of each (n x C).
std::vector<std::vector<double>> evaluate(Context* ctx, const PnnModel& m,
                                          std::span<const float> xv,
                                          const std::vector<std::vector<double>>& candidates,
                                          Profiler* profiler) {
  std::vector<std::vector<double>> out;
  if (!ctx) {
    Profiler::CpuScope scope(profiler, "pnn_sigma_sweep");
    for (const auto& sigma : candidates)
      out.push_back(
          kernel_distance_cpu(xv, m.refs, pnn_scale(m.groups, sigma), KernelMode::LogSum));
    return out;
  }
  const uint32_t n = uint32_t(xv.size() / m.dims());
  KernelDistancePass pass(*ctx, KernelMode::LogSum, m.refs);
  KernelRefsGpu refs(*ctx, m.refs);
  Buffer<float> queries(*ctx, xv);
  std::vector<std::unique_ptr<Buffer<float>>> scales, results;
  CommandList list(*ctx);
  list.begin();
  list.begin_region("pnn_sigma_sweep");
  for (const auto& sigma : candidates) {
    auto s = pnn_scale(m.groups, sigma);
    scales.push_back(std::make_unique<Buffer<float>>(*ctx, std::span<const float>(s)));
    results.push_back(std::make_unique<Buffer<float>>(*ctx, size_t(n) * m.classes()));
    if (results.size() > 1) list.concurrent();
    pass.record(list, queries, n, refs, *scales.back(), *results.back());
  }
  list.end_region();
  list.end();
  list.run(profiler);
  for (auto& r : results) {
    auto f = r->download();
    out.emplace_back(f.begin(), f.end());
  }
  return out;
}

}  // namespace

SigmaSweepResult pnn_select_sigma(Context* ctx, PnnModel& m, std::span<const float> xv,
                                  std::span<const int32_t> yv, Profiler* profiler) {
  if (yv.empty() || xv.size() != yv.size() * m.dims())
    throw std::invalid_argument("validation set: " + std::to_string(yv.size()) + " labels for " +
                                std::to_string(xv.size() / m.dims()) + " rows of " +
                                std::to_string(m.dims()) + " columns");
  for (int32_t y : yv) class_index(m, y);  // every validation label must be a known class
  const size_t G = m.groups.size(), R = m.refs.rows();
  std::vector<double> base(G, 0.0);
  uint32_t first = 0;
  for (size_t g = 0; g < G; ++g) {
    for (uint32_t d = first; d < first + m.groups[g]; ++d) {
      double mean = 0, ss = 0;
      for (size_t r = 0; r < R; ++r) mean += m.refs.data[r * m.dims() + d];
      mean /= double(R);
      for (size_t r = 0; r < R; ++r) ss += std::pow(m.refs.data[r * m.dims() + d] - mean, 2);
      base[g] += ss / double(R);
    }
    base[g] = std::sqrt(base[g]);
    if (!(base[g] > 0)) base[g] = 1.0;
    first += m.groups[g];
  }
  const int kSteps = 16;
  auto factor = [](int k) { return std::pow(10.0, -2.0 + 2.5 * k / (kSteps - 1)); };
  SigmaSweepResult best;
  Score best_score;
  auto sweep = [&](const std::vector<std::vector<double>>& candidates) {
    auto sums = evaluate(ctx, m, xv, candidates, profiler);
    best.evaluations += uint32_t(candidates.size());
    for (size_t i = 0; i < candidates.size(); ++i) {
      Score s = score(m, sums[i], yv);
      if (s.better_than(best_score)) {
        best_score = s;
        best.sigma = candidates[i];
      }
    }
  };
  std::vector<std::vector<double>> common;
  for (int k = 0; k < kSteps; ++k) {
    std::vector<double> s(G);
    for (size_t g = 0; g < G; ++g) s[g] = base[g] * factor(k);
    common.push_back(s);
  }
  sweep(common);
  for (int round = 0; G > 1 && round < 2; ++round) {
    for (size_t g = 0; g < G; ++g) {
      std::vector<std::vector<double>> candidates;
      for (int k = 0; k < kSteps; ++k) {
        auto s = best.sigma;
        s[g] = base[g] * factor(k);
        candidates.push_back(s);
      }
      sweep(candidates);
    }
  }
  best.accuracy = best_score.accuracy;
  best.mean_log_posterior = best_score.mean_log_posterior;
  m.sigma = best.sigma;
  return best;
}

}  // namespace vkt::classify
