// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/fusion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace vkt::fusion {

PatchLabels majority_vote(std::span<const int32_t> sample_patch,
                          std::span<const int32_t> sample_label,
                          std::span<const float> sample_probs, size_t patches, int classes) {
  if (sample_patch.size() != sample_label.size())
    throw std::invalid_argument("majority_vote: " + std::to_string(sample_patch.size()) +
                                " patch indices for " + std::to_string(sample_label.size()) +
                                " labels");
  bool have_probs = !sample_probs.empty();
  if (have_probs && sample_probs.size() != sample_label.size() * size_t(classes))
    throw std::invalid_argument("majority_vote: probabilities are not samples x classes");
  std::vector<uint32_t> count(patches * classes, 0), total(patches, 0);
  std::vector<double> prob(patches * classes, 0.0);
  for (size_t s = 0; s < sample_label.size(); ++s) {
    int32_t j = sample_patch[s], c = sample_label[s];
    if (j < 0 || size_t(j) >= patches) continue;
    if (c < 0 || c >= classes)
      throw std::invalid_argument("majority_vote: label " + std::to_string(c) + " out of range");
    ++count[size_t(j) * classes + c];
    ++total[j];
    for (int k = 0; k < classes; ++k)
      prob[size_t(j) * classes + k] +=
          have_probs ? sample_probs[s * classes + k] : (k == c ? 1.0 : 0.0);
  }
  PatchLabels out;
  out.label.assign(patches, -1);
  out.confidence.assign(patches, 0.0f);
  for (size_t j = 0; j < patches; ++j) {
    if (total[j] == 0) continue;
    int best = 0;
    for (int k = 1; k < classes; ++k) {
      uint32_t ck = count[j * classes + k], cb = count[j * classes + best];
      if (ck > cb || (ck == cb && prob[j * classes + k] > prob[j * classes + best])) best = k;
    }
    out.label[j] = best;
    out.confidence[j] = float(prob[j * classes + best] / double(total[j]));
  }
  return out;
}

void check_chain(const ChainMrf& m) {
  size_t n = m.forward.size();
  auto check = [&](const PatchLabels& p, const std::string& what) {
    if (p.label.size() != n || p.confidence.size() != n)
      throw std::invalid_argument("chain MRF: " + what + " has " + std::to_string(p.label.size()) +
                                  " patches, the forward node " + std::to_string(n));
    for (size_t i = 0; i < n; ++i) {
      if (p.label[i] < -1 || p.label[i] >= m.classes)
        throw std::invalid_argument("chain MRF: " + what + " label out of range at patch " +
                                    std::to_string(i));
      if (!(p.confidence[i] >= 0) || !std::isfinite(p.confidence[i]))
        throw std::invalid_argument("chain MRF: " + what + " weight not finite and >= 0 at patch " +
                                    std::to_string(i));
    }
  };
  if (m.forward.confidence.size() != n)
    throw std::invalid_argument("chain MRF: forward weights and labels differ in length");
  check(m.forward, "forward node");
  for (size_t k = 0; k < m.others.size(); ++k) check(m.others[k], "node " + std::to_string(k + 1));
  if (m.classes < 2 || m.classes > 4)
    throw std::invalid_argument("chain MRF: 2..4 classes (one-hot codes of 4 bits)");
  if (!m.cost.empty() && m.cost.size() != m.others.size() + 1)
    throw std::invalid_argument("chain MRF: " + std::to_string(m.cost.size()) +
                                " cost tables for " + std::to_string(m.others.size() + 1) +
                                " nodes");
  for (const std::vector<double>& c : m.cost) {
    if (!c.empty() && c.size() != size_t(m.classes) * m.classes)
      throw std::invalid_argument("chain MRF: a cost table is not classes x classes");
    for (double v : c)
      if (!(v >= 0) || !std::isfinite(v))
        throw std::invalid_argument("chain MRF: costs must be finite and >= 0");
  }
  if (!(m.p >= 0)) throw std::invalid_argument("chain MRF: p must be >= 0");
}

double reliability_weight(double a, int classes, double eps) {
  if (classes < 2) throw std::invalid_argument("reliability_weight: at least 2 classes");
  double lo = 1.0 / classes;
  if (!(eps > 0) || !(lo + eps < 1 - eps))
    throw std::invalid_argument("reliability_weight: eps must lie in (0, (1 - 1/C) / 2)");
  if (!std::isfinite(a)) throw std::invalid_argument("reliability_weight: accuracy not finite");
  a = std::clamp(a, lo + eps, 1 - eps);
  return std::log(a * (classes - 1) / (1 - a));
}

PatchLabels scaled(const PatchLabels& p, double w) {
  if (!(w >= 0) || !std::isfinite(w))
    throw std::invalid_argument("scaled: weight must be finite and >= 0");
  PatchLabels out = p;
  for (float& c : out.confidence) c = float(c * w);
  return out;
}

PatchLabels scaled(const PatchLabels& p, std::span<const double> w) {
  for (double x : w)
    if (!(x >= 0) || !std::isfinite(x))
      throw std::invalid_argument("scaled: weights must be finite and >= 0");
  PatchLabels out = p;
  for (size_t i = 0; i < out.size(); ++i) {
    int32_t l = out.label[i];
    if (l < 0) continue;
    if (size_t(l) >= w.size()) throw std::invalid_argument("scaled: label without a weight");
    out.confidence[i] = float(out.confidence[i] * w[l]);
  }
  return out;
}

std::vector<double> confusion_costs(const std::array<std::array<uint32_t, 4>, 4>& confusion,
                                    int classes) {
  if (classes < 2 || classes > 4) throw std::invalid_argument("confusion_costs: 2..4 classes");
  auto log_p = [&](int x, int y) {  // log P(y | x), add-one smoothed
    double row = 0;
    for (int k = 0; k < classes; ++k) row += confusion[x][k];
    return std::log((confusion[x][y] + 1.0) / (row + classes));
  };
  std::vector<double> c(size_t(classes) * classes, 0.0);
  for (int y = 0; y < classes; ++y)
    for (int x = 0; x < classes; ++x)
      if (x != y) c[size_t(y) * classes + x] = std::max(0.0, log_p(y, y) - log_p(x, y));
  return c;
}

namespace {

// Node k's term (0 forward, 1 + j others[j]) for x = state against its label y, weight w.
inline double node_term(const ChainMrf& m, size_t k, int state, int y, float w) {
  if (k >= m.cost.size() || m.cost[k].empty()) return w * label_differs(state, y);
  return w * m.cost[k][size_t(y) * m.classes + state];
}

// The unary terms of x_i = state (Phi_i + Lambda_i).
double unary_energy(const ChainMrf& m, size_t n, size_t i, int state) {
  double e = 0;
  if (m.forward.label[i] >= 0)
    e += node_term(m, 0, state, m.forward.label[i], m.forward.confidence[i]);
  ptrdiff_t o = ptrdiff_t(i) - m.lag;
  if (o >= 0 && size_t(o) < n)
    for (size_t k = 0; k < m.others.size(); ++k)
      if (m.others[k].label[o] >= 0)
        e += node_term(m, k + 1, state, m.others[k].label[o], m.others[k].confidence[o]);
  return e;
}

// The energy terms that involve x_i = state (Phi_i + Lambda_i + both Psi cliques).
double local_energy(const ChainMrf& m, std::span<const int32_t> x, size_t i, int state) {
  double e = unary_energy(m, x.size(), i, state);
  if (i > 0) e += m.p * label_differs(state, x[i - 1]);
  if (i + 1 < x.size()) e += m.p * label_differs(x[i + 1], state);
  return e;
}

}  // namespace

double chain_mrf_energy(const ChainMrf& m, std::span<const int32_t> x) {
  double e = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    e += unary_energy(m, x.size(), i, x[i]);
    if (i > 0) e += m.p * label_differs(x[i], x[i - 1]);
  }
  return e;
}

ChainMrfResult chain_mrf_icm(const ChainMrf& m) {
  check_chain(m);
  size_t n = m.forward.size();
  ChainMrfResult r;
  r.labels.resize(n);
  for (size_t i = 0; i < n; ++i) {
    int y = m.forward.label[i];
    if (y < 0) {  // no forward observation: the others' weighted choice
      std::array<double, 4> w{};
      ptrdiff_t o = ptrdiff_t(i) - m.lag;
      if (o >= 0 && size_t(o) < n)
        for (const PatchLabels& s : m.others)
          if (s.label[o] >= 0) w[s.label[o]] += s.confidence[o] + 1e-6;
      y = 0;
      for (int k = 1; k < m.classes; ++k)
        if (w[k] > w[y]) y = k;
    }
    if (m.start == ChainMrf::Start::Unary) {
      double best_e = unary_energy(m, n, i, y);
      for (int s = 0; s < m.classes; ++s) {
        double e = unary_energy(m, n, i, s);
        if (e < best_e - 1e-12) y = s, best_e = e;
      }
    }
    r.labels[i] = y;
  }
  r.initial_energy = chain_mrf_energy(m, r.labels);
  for (r.sweeps = 0; r.sweeps < m.max_sweeps;) {
    ++r.sweeps;
    bool changed = false;
    for (size_t i = 0; i < n; ++i) {
      int best = r.labels[i];
      double best_e = local_energy(m, r.labels, i, best);
      for (int s = 0; s < m.classes; ++s) {
        double e = local_energy(m, r.labels, i, s);
        if (e < best_e - 1e-12) {
          best = s;
          best_e = e;
        }
      }
      if (best != r.labels[i]) {
        r.labels[i] = best;
        changed = true;
      }
    }
    if (!changed) break;
  }
  r.final_energy = chain_mrf_energy(m, r.labels);
  for (size_t i = 0; i < n; ++i) r.changed += r.labels[i] != m.forward.label[i];
  return r;
}

ChainMrfResult chain_mrf_exact(const ChainMrf& m) {
  ChainMrf start = m;  // x = y, no sweep: initial_energy as ICM's from 001's start
  start.max_sweeps = 0;
  start.start = ChainMrf::Start::Forward;
  ChainMrfResult r = chain_mrf_icm(start);
  const size_t n = m.forward.size();
  const int C = m.classes;
  if (n == 0) return r;
  auto unary = [&](size_t i, int state) { return unary_energy(m, n, i, state); };
  std::vector<double> cost(C), next(C);
  std::vector<int> from(n * C, 0);
  for (int c = 0; c < C; ++c) cost[c] = unary(0, c);
  for (size_t i = 1; i < n; ++i) {
    for (int c = 0; c < C; ++c) {
      int best = 0;
      double best_e = cost[0] + m.p * label_differs(c, 0);
      for (int b = 1; b < C; ++b) {
        double e = cost[b] + m.p * label_differs(c, b);
        if (e < best_e - 1e-12) best = b, best_e = e;
      }
      from[i * C + c] = best;
      next[c] = best_e + unary(i, c);
    }
    cost = next;
  }
  int state = 0;
  for (int c = 1; c < C; ++c)
    if (cost[c] < cost[state] - 1e-12) state = c;
  for (size_t i = n; i-- > 0;) {
    r.labels[i] = state;
    state = from[i * C + state];
  }
  r.sweeps = 0;
  r.final_energy = chain_mrf_energy(m, r.labels);
  r.changed = 0;
  for (size_t i = 0; i < n; ++i) r.changed += r.labels[i] != m.forward.label[i];
  return r;
}

Accuracy accuracy(std::span<const int32_t> truth, std::span<const int32_t> predicted,
                  std::span<const uint8_t> mask) {
  if (truth.size() != predicted.size() || (!mask.empty() && mask.size() != truth.size()))
    throw std::invalid_argument("accuracy: truth, labels and mask differ in length");
  Accuracy a;
  std::array<size_t, 4> right{};
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0 || truth[i] > 3 || (!mask.empty() && !mask[i])) continue;
    ++a.patches[truth[i]];
    right[truth[i]] += predicted[i] == truth[i];
  }
  double sum = 0;
  int present = 0;
  for (int k = 0; k < 4; ++k) {
    if (a.patches[k] == 0) {
      a.per_class[k] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    a.per_class[k] = double(right[k]) / double(a.patches[k]);
    sum += a.per_class[k];
    ++present;
  }
  a.average = present ? sum / present : std::numeric_limits<double>::quiet_NaN();
  return a;
}

}  // namespace vkt::fusion
