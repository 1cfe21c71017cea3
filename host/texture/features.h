// SPDX-License-Identifier: Apache-2.0
// Haralick texture features of normalised GLCMs: the twenty of seed 001 (Sec. 2.2.2, its
// ref. [10]) and the four of seed 002 (Eq. 2-8), plus skimage's ASM. CPU reference in double.
//
// Notation: p(i,j) the normalised matrix (sums to 1), i, j grey levels counted from g0
// (Conventions::first_level: 1 in the paper convention as in Haralick 1973 and MATLAB, 0 in
// skimage's), L levels. px(i) = sum_j p(i,j), py(j) = sum_i p(i,j), mux = sum i px(i),
// muy = sum j py(j), sx^2 = sum (i-mux)^2 px(i), sy^2 likewise. p_{x+y}(k) = sum_{i+j=k} p,
// k = 2 g0 .. 2 g0 + 2L - 2; p_{x-y}(k) = sum_{|i-j|=k} p, k = 0..L-1. log is natural unless
// Conventions::log_base says otherwise; 0 log 0 = 0.
//
//  autocorrelation      sum i j p                                  Soh & Tsatsoulis 1999
//  contrast             sum (i-j)^2 p                              Haralick f2; 002 Eq. 2
//  correlation          sum (i-mux)(j-muy) p / (sx sy)             Haralick f3; 002 Eq. 3 (*)
//  cluster_prominence   sum (i+j-mux-muy)^4 p                      Soh 1999
//  cluster_shade        sum (i+j-mux-muy)^3 p                      Soh 1999
//  dissimilarity        sum |i-j| p                                Soh 1999; skimage
//  energy               sum p^2 (= ASM)  | root: sqrt(ASM)         002 Eq. 7, MATLAB | skimage
//  entropy              -sum p log p                               Haralick f9
//  homogeneity          sum p / (1+|i-j|) | squared: 1/(1+(i-j)^2) 002 Eq. 8, MATLAB | skimage,
//  Haralick f5 max_probability      max p                                      Soh 1999
//  sum_of_squares       sum (i-mux)^2 p                            Haralick f4 (mu read as mux)
//  sum_average          sum k p_{x+y}(k)                           Haralick f6
//  sum_variance         sum (k - sum_average)^2 p_{x+y}(k)         Haralick f7 (**)
//  sum_entropy          -sum p_{x+y} log p_{x+y}                   Haralick f8
//  difference_variance  sum (k - mud)^2 p_{x-y}(k), mud = sum k p_{x-y}   Haralick f10
//  difference_entropy   -sum p_{x-y} log p_{x-y}                   Haralick f11
//  imc1                 (HXY - HXY1) / max(HX, HY)                 Haralick f12 (0 if HX=HY=0)
//  imc2                 sqrt(1 - exp(-2 (HXY2 - HXY)))             Haralick f13
//  idn                  sum p / (1 + |i-j| / L)                    Clausi 2002
//  idmn                 sum p / (1 + (i-j)^2 / L^2)                Clausi 2002
//  ASM                  sum p^2                                    Haralick f1; skimage
// HX, HY: entropies of px, py; HXY the entropy of p; HXY1 = -sum p log(px py),
// HXY2 = -sum px py log(px py) (both equal HX + HY, so HXY - HXY1 is minus the mutual
// information; the GPU sums it as sum q g(p/q - 1), q = px py, g(d) = (1+d) log(1+d) - d >= 0,
// which does not cancel for near-independent images).
// (*) 002 prints sigma_i as a variance (Eq. 5); we divide by standard deviations as Haralick,
//     MATLAB and skimage do (bounded in [-1, 1]); Correlation::Variance gives 002's literal form.
//     A constant marginal (sx or sy = 0) gives Conventions::constant_correlation (default 1, as
//     skimage; MATLAB gives NaN).
// (**) Haralick's paper prints (k - f8)^2 (sum entropy), a known typo that some codes copy;
//     SumVariance::AboutSumEntropy reproduces it.
#pragma once
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace vkt::texture {

enum Feature : int {
  kAutocorrelation,
  kContrast,
  kCorrelation,
  kClusterProminence,
  kClusterShade,
  kDissimilarity,
  kEnergy,
  kEntropy,
  kHomogeneity,
  kMaxProbability,
  kSumOfSquares,
  kSumAverage,
  kSumVariance,
  kSumEntropy,
  kDifferenceVariance,
  kDifferenceEntropy,
  kImc1,
  kImc2,
  kIdn,
  kIdmn,
  kAsm,
  kFeatureCount
};
constexpr int kPaperFeatureCount = 20;  // the twenty of seed 001; "all" selects these

const std::vector<std::string>& feature_names();  // kFeatureCount names in enum order
// "all" -> the twenty of 001; else comma-separated names (case-insensitive, '-' = '_').
// Throws std::invalid_argument naming an unknown feature.
std::vector<int> parse_features(const std::string& list);

struct Conventions {
  enum class Homogeneity { Absolute, Squared } homogeneity = Homogeneity::Absolute;
  enum class Energy { Asm, Root } energy = Energy::Asm;
  enum class Correlation { StdDev, Variance } correlation = Correlation::StdDev;
  enum class SumVariance {
    AboutSumAverage,
    AboutSumEntropy
  } sum_variance = SumVariance::AboutSumAverage;
  int first_level = 1;  // grey levels counted from 1 (Haralick, MATLAB) or 0 (skimage)
  double log_base = 2.718281828459045;  // e (Haralick's exp in f13, skimage's entropy) or 2
  double constant_correlation = 1.0;    // correlation when sx or sy is 0
};
Conventions paper_conventions();    // the defaults above: seed 002's Eq. 2-8 where it speaks
Conventions skimage_conventions();  // graycoprops: squared homogeneity, sqrt energy, levels from 0
Conventions conventions_named(const std::string& name);  // "paper" | "skimage"

// Features of `matrices` normalised L x L matrices: [matrix][kFeatureCount].
std::vector<double> features_cpu(std::span<const double> matrices, int levels,
                                 const Conventions& c);

// Picks columns `which` out of [rows][kFeatureCount].
template <class T>
std::vector<float> select_features(std::span<const T> all, std::span<const int> which) {
  size_t rows = all.size() / kFeatureCount;
  std::vector<float> out(rows * which.size());
  for (size_t r = 0; r < rows; ++r)
    for (size_t f = 0; f < which.size(); ++f)
      out[r * which.size() + f] = float(all[r * kFeatureCount + which[f]]);
  return out;
}

}  // namespace vkt::texture
