// SPDX-License-Identifier: Apache-2.0
#include "host/texture/features.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace vkt::texture {

const std::vector<std::string>& feature_names() {
  static const std::vector<std::string> names = {"autocorrelation",
                                                 "contrast",
                                                 "correlation",
                                                 "cluster_prominence",
                                                 "cluster_shade",
                                                 "dissimilarity",
                                                 "energy",
                                                 "entropy",
                                                 "homogeneity",
                                                 "max_probability",
                                                 "sum_of_squares",
                                                 "sum_average",
                                                 "sum_variance",
                                                 "sum_entropy",
                                                 "difference_variance",
                                                 "difference_entropy",
                                                 "imc1",
                                                 "imc2",
                                                 "idn",
                                                 "idmn",
                                                 "ASM"};
  return names;
}

namespace {

std::string canonical(std::string s) {
  for (char& ch : s) ch = ch == '-' ? '_' : char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

}  // namespace

std::vector<int> parse_features(const std::string& list) {
  std::vector<int> out;
  if (canonical(list) == "all") {
    for (int f = 0; f < kPaperFeatureCount; ++f) out.push_back(f);
    return out;
  }
  size_t start = 0;
  while (start <= list.size()) {
    size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    std::string name = canonical(list.substr(start, end - start));
    const auto& names = feature_names();
    auto it = std::find_if(names.begin(), names.end(),
                           [&](const std::string& n) { return canonical(n) == name; });
    if (it == names.end()) {
      throw std::invalid_argument("unknown feature '" + list.substr(start, end - start) +
                                  "' (vkterrain features glcm --list names them)");
    }
    out.push_back(int(it - names.begin()));
    start = end + 1;
  }
  return out;
}

Conventions paper_conventions() { return Conventions{}; }

Conventions skimage_conventions() {
  Conventions c;
  c.homogeneity = Conventions::Homogeneity::Squared;
  c.energy = Conventions::Energy::Root;
  c.first_level = 0;
  return c;
}

Conventions conventions_named(const std::string& name) {
  if (name == "paper") return paper_conventions();
  if (name == "skimage") return skimage_conventions();
  throw std::invalid_argument("unknown convention '" + name + "' (paper or skimage)");
}

namespace {

// x log_b x with 0 log 0 = 0.
double xlogx(double x, double inv_ln_base) { return x > 0 ? x * std::log(x) * inv_ln_base : 0.0; }

// The literal definitions of features.h, summed over the full matrix in double.
void features_of(const double* p, int L, const Conventions& c, double* f) {
  const double g0 = c.first_level, inv_ln = 1.0 / std::log(c.log_base);
  std::vector<double> px(L, 0.0), py(L, 0.0), psum(2 * L - 1, 0.0), pdiff(L, 0.0);
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) {
      double v = p[i * L + j];
      px[i] += v;
      py[j] += v;
      psum[i + j] += v;
      pdiff[std::abs(i - j)] += v;
    }
  double mux = 0, muy = 0, hx = 0, hy = 0;
  int nonzero_x = 0, nonzero_y = 0;
  for (int i = 0; i < L; ++i) {
    mux += (i + g0) * px[i];
    muy += (i + g0) * py[i];
    hx -= xlogx(px[i], inv_ln);
    hy -= xlogx(py[i], inv_ln);
    nonzero_x += px[i] > 0;
    nonzero_y += py[i] > 0;
  }
  double varx = 0, vary = 0;
  for (int i = 0; i < L; ++i) {
    varx += (i + g0 - mux) * (i + g0 - mux) * px[i];
    vary += (i + g0 - muy) * (i + g0 - muy) * py[i];
  }
  double autoc = 0, contrast = 0, cov = 0, prom = 0, shade = 0, dissim = 0, asm_ = 0, hxy = 0;
  double homog = 0, maxp = 0, sos = 0, idn = 0, idmn = 0, hxy1 = 0, hxy2 = 0;
  for (int i = 0; i < L; ++i)
    for (int j = 0; j < L; ++j) {
      double v = p[i * L + j], a = i + g0, b = j + g0, d = i - j, s = a + b - mux - muy;
      autoc += a * b * v;
      contrast += d * d * v;
      cov += (a - mux) * (b - muy) * v;
      prom += s * s * s * s * v;
      shade += s * s * s * v;
      dissim += std::abs(d) * v;
      asm_ += v * v;
      hxy -= xlogx(v, inv_ln);
      homog +=
          v / (1.0 + (c.homogeneity == Conventions::Homogeneity::Squared ? d * d : std::abs(d)));
      maxp = std::max(maxp, v);
      sos += (a - mux) * (a - mux) * v;
      idn += v / (1.0 + std::abs(d) / L);
      idmn += v / (1.0 + d * d / (double(L) * L));
      double q = px[i] * py[j];
      if (v > 0) hxy1 -= v * std::log(q) * inv_ln;
      hxy2 -= xlogx(q, inv_ln);
    }
  double sum_avg = 0, sum_ent = 0, diff_mean = 0, diff_ent = 0;
  for (int k = 0; k < 2 * L - 1; ++k) {
    sum_avg += (k + 2 * g0) * psum[k];
    sum_ent -= xlogx(psum[k], inv_ln);
  }
  for (int k = 0; k < L; ++k) {
    diff_mean += k * pdiff[k];
    diff_ent -= xlogx(pdiff[k], inv_ln);
  }
  double centre = c.sum_variance == Conventions::SumVariance::AboutSumAverage ? sum_avg : sum_ent;
  double sum_var = 0, diff_var = 0;
  for (int k = 0; k < 2 * L - 1; ++k)
    sum_var += (k + 2 * g0 - centre) * (k + 2 * g0 - centre) * psum[k];
  for (int k = 0; k < L; ++k) diff_var += (k - diff_mean) * (k - diff_mean) * pdiff[k];

  // A marginal with a single non-zero level has exactly zero spread.
  bool constant = nonzero_x <= 1 || nonzero_y <= 1;
  double denom =
      c.correlation == Conventions::Correlation::StdDev ? std::sqrt(varx * vary) : varx * vary;
  double hmax = std::max(hx, hy);

  f[kAutocorrelation] = autoc;
  f[kContrast] = contrast;
  f[kCorrelation] = constant ? c.constant_correlation : cov / denom;
  f[kClusterProminence] = prom;
  f[kClusterShade] = shade;
  f[kDissimilarity] = dissim;
  f[kEnergy] = c.energy == Conventions::Energy::Asm ? asm_ : std::sqrt(asm_);
  f[kEntropy] = hxy;
  f[kHomogeneity] = homog;
  f[kMaxProbability] = maxp;
  f[kSumOfSquares] = sos;
  f[kSumAverage] = sum_avg;
  f[kSumVariance] = sum_var;
  f[kSumEntropy] = sum_ent;
  f[kDifferenceVariance] = diff_var;
  f[kDifferenceEntropy] = diff_ent;
  f[kImc1] = hmax > 0 ? (hxy - hxy1) / hmax : 0.0;
  f[kImc2] = std::sqrt(std::max(0.0, 1.0 - std::exp(-2.0 * (hxy2 - hxy))));
  f[kIdn] = idn;
  f[kIdmn] = idmn;
  f[kAsm] = asm_;
}

}  // namespace

std::vector<double> features_cpu(std::span<const double> matrices, int levels,
                                 const Conventions& c) {
  if (levels < 2 || levels > 256) throw std::invalid_argument("levels must be in [2, 256]");
  if (!(c.log_base > 1.0)) throw std::invalid_argument("log base must be > 1");
  size_t LL = size_t(levels) * levels;
  if (matrices.size() % LL != 0)
    throw std::invalid_argument("matrix data is not a multiple of L x L");
  size_t m = matrices.size() / LL;
  std::vector<double> out(m * kFeatureCount);
  for (size_t k = 0; k < m; ++k)
    features_of(matrices.data() + k * LL, levels, c, out.data() + k * kFeatureCount);
  return out;
}

}  // namespace vkt::texture
