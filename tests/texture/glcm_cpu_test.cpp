// SPDX-License-Identifier: Apache-2.0
// CPU reference of the GLCM and its features: scikit-image's documented examples, closed forms
// (constant image, stripes, checkerboard), the conventions, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "host/texture/features.h"
#include "host/texture/glcm.h"

namespace vkt::texture {
namespace {

// skimage's docstring image (graycomatrix / graycoprops examples).
const std::vector<uint8_t> kSkimageImage = {0, 0, 1, 1, 0, 0, 1, 1, 0, 2, 2, 2, 2, 2, 3, 3};

LevelBatch skimage_batch() { return LevelBatch{1, 4, 4, 4, kSkimageImage}; }

TEST(GlcmCpu, OffsetsFollowSkimage) {
  std::vector<int> d = {1, 2};
  std::vector<double> a = {0, 45, 90, 135};
  auto o = offsets_from(d, a);
  // Like skimage, diagonal offsets are rounded: d = 2 at 45 degrees is (1, 1), not (2, 2)
  // (MATLAB's graycomatrix would use (2, -2)).
  std::vector<Offset> expect = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {2, 0}, {1, 1}, {0, 2}, {-1, 1}};
  EXPECT_EQ(o, expect);
  std::vector<int> bad = {0};
  EXPECT_THROW(offsets_from(bad, a), std::invalid_argument);
}

TEST(GlcmCpu, MatchesSkimageDocstringCounts) {
  // graycomatrix(image, [1], [0, pi/4, pi/2, 3pi/4], levels=4) as printed in skimage's docs.
  const uint32_t expect[4][16] = {{2, 2, 1, 0, 0, 2, 0, 0, 0, 0, 3, 1, 0, 0, 0, 1},
                                  {1, 1, 3, 0, 0, 1, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0},
                                  {3, 0, 2, 0, 0, 2, 2, 0, 0, 0, 1, 2, 0, 0, 0, 0},
                                  {2, 0, 0, 0, 1, 1, 2, 0, 0, 0, 2, 1, 0, 0, 0, 0}};
  std::vector<int> d = {1};
  std::vector<double> a = {0, 45, 90, 135};
  GlcmOptions o{offsets_from(d, a), false, false};
  auto p = glcm_cpu(skimage_batch(), o);
  ASSERT_EQ(p.size(), 4u * 16u);
  for (int m = 0; m < 4; ++m) {
    double total = double(pair_count(o.offsets[m], 4, 4));
    for (int e = 0; e < 16; ++e)
      EXPECT_DOUBLE_EQ(p[m * 16 + e] * total, expect[m][e]) << "angle " << m << " entry " << e;
  }
}

TEST(GlcmCpu, SkimageContrastDocstring) {
  // graycoprops(graycomatrix(image, [1, 2], [0, pi/2], levels=4, normed=True, symmetric=True),
  // 'contrast') == [[0.58333333, 1.], [1.25, 2.75]].
  std::vector<int> d = {1, 2};
  std::vector<double> a = {0, 90};
  GlcmOptions o{offsets_from(d, a), true, false};
  auto f = features_cpu(glcm_cpu(skimage_batch(), o), 4, skimage_conventions());
  const double expect[4] = {0.58333333333333333, 1.0, 1.25, 2.75};
  for (int m = 0; m < 4; ++m) EXPECT_NEAR(f[m * kFeatureCount + kContrast], expect[m], 1e-12);
}

TEST(GlcmCpu, SkimageAllSixProperties) {
  // Hand-computed from skimage's formulas on the docstring image, symmetric, normed, d = 1.
  // E.g. angle 0: P + P^T = [[4,2,1,0],[2,4,0,0],[1,0,6,1],[0,0,1,2]] / 24, so ASM = 84 / 576.
  struct Row {
    double contrast, dissimilarity, homogeneity, energy, correlation, asm_;
  };
  const Row expect[4] = {
      {0.5833333333333333, 0.4166666666666667, 0.8083333333333335, 0.38188130791298663,
       0.7195325542570953, 0.14583333333333331},
      {1.777777777777778, 1.1111111111111112, 0.5111111111111112, 0.34246744460938755,
       0.1627906976744186, 0.11728395061728394},
      {1.0, 0.6666666666666666, 0.7, 0.37267799624996495, 0.4857142857142858, 0.1388888888888889},
      {0.4444444444444444, 0.4444444444444444, 0.7777777777777778, 0.3849001794597505,
       0.7352941176470589, 0.14814814814814814}};
  std::vector<int> d = {1};
  std::vector<double> a = {0, 45, 90, 135};
  GlcmOptions o{offsets_from(d, a), true, false};
  auto f = features_cpu(glcm_cpu(skimage_batch(), o), 4, skimage_conventions());
  for (int m = 0; m < 4; ++m) {
    const double* r = f.data() + m * kFeatureCount;
    EXPECT_NEAR(r[kContrast], expect[m].contrast, 1e-12) << m;
    EXPECT_NEAR(r[kDissimilarity], expect[m].dissimilarity, 1e-12) << m;
    EXPECT_NEAR(r[kHomogeneity], expect[m].homogeneity, 1e-12) << m;
    EXPECT_NEAR(r[kEnergy], expect[m].energy, 1e-12) << m;
    EXPECT_NEAR(r[kCorrelation], expect[m].correlation, 1e-12) << m;
    EXPECT_NEAR(r[kAsm], expect[m].asm_, 1e-12) << m;
  }
}

// A constant image: p = delta(v, v).
TEST(GlcmCpu, ConstantImageClosedForm) {
  const int L = 16, v = 5;
  LevelBatch b{1, 9, 7, L, std::vector<uint8_t>(63, uint8_t(v))};
  std::vector<int> d = {1};
  std::vector<double> a = {0, 45, 90, 135};
  for (bool sym : {false, true}) {
    GlcmOptions o{offsets_from(d, a), sym, true};
    auto f = features_cpu(glcm_cpu(b, o), L, paper_conventions());
    const double g = v + 1;  // levels counted from 1
    EXPECT_DOUBLE_EQ(f[kAutocorrelation], g * g);
    EXPECT_DOUBLE_EQ(f[kContrast], 0);
    EXPECT_DOUBLE_EQ(f[kCorrelation], 1);  // the documented constant-image value
    EXPECT_DOUBLE_EQ(f[kClusterProminence], 0);
    EXPECT_DOUBLE_EQ(f[kClusterShade], 0);
    EXPECT_DOUBLE_EQ(f[kDissimilarity], 0);
    EXPECT_DOUBLE_EQ(f[kEnergy], 1);
    EXPECT_DOUBLE_EQ(f[kEntropy], 0);
    EXPECT_DOUBLE_EQ(f[kHomogeneity], 1);
    EXPECT_DOUBLE_EQ(f[kMaxProbability], 1);
    EXPECT_DOUBLE_EQ(f[kSumOfSquares], 0);
    EXPECT_DOUBLE_EQ(f[kSumAverage], 2 * g);
    EXPECT_DOUBLE_EQ(f[kSumVariance], 0);
    EXPECT_DOUBLE_EQ(f[kSumEntropy], 0);
    EXPECT_DOUBLE_EQ(f[kDifferenceVariance], 0);
    EXPECT_DOUBLE_EQ(f[kDifferenceEntropy], 0);
    EXPECT_DOUBLE_EQ(f[kImc1], 0);
    EXPECT_DOUBLE_EQ(f[kImc2], 0);
    EXPECT_DOUBLE_EQ(f[kIdn], 1);
    EXPECT_DOUBLE_EQ(f[kIdmn], 1);
    EXPECT_DOUBLE_EQ(f[kAsm], 1);
  }
  Conventions nan_corr = paper_conventions();
  nan_corr.constant_correlation = std::nan("");
  GlcmOptions o{{{1, 0}}, true, false};
  EXPECT_TRUE(std::isnan(features_cpu(glcm_cpu(b, o), L, nan_corr)[kCorrelation]));
}

// Two levels a = 0 and b = L - 1 that always differ across the offset: symmetric p(a,b) =
// p(b,a) = 1/2. Every feature has a closed form (levels counted from g0).
void expect_alternating(const double* f, int L, double g0, double tol) {
  const double a = g0, b = L - 1 + g0, d = L - 1, ln2 = std::numbers::ln2;
  EXPECT_NEAR(f[kAutocorrelation], a * b, tol);
  EXPECT_NEAR(f[kContrast], d * d, tol);
  EXPECT_NEAR(f[kCorrelation], -1, tol);
  EXPECT_NEAR(f[kClusterProminence], 0, tol);
  EXPECT_NEAR(f[kClusterShade], 0, tol);
  EXPECT_NEAR(f[kDissimilarity], d, tol);
  EXPECT_NEAR(f[kEnergy], 0.5, tol);
  EXPECT_NEAR(f[kEntropy], ln2, tol);
  EXPECT_NEAR(f[kHomogeneity], 1 / (1 + d), tol);
  EXPECT_NEAR(f[kMaxProbability], 0.5, tol);
  EXPECT_NEAR(f[kSumOfSquares], d * d / 4, tol);
  EXPECT_NEAR(f[kSumAverage], a + b, tol);
  EXPECT_NEAR(f[kSumVariance], 0, tol);
  EXPECT_NEAR(f[kSumEntropy], 0, tol);
  EXPECT_NEAR(f[kDifferenceVariance], 0, tol);
  EXPECT_NEAR(f[kDifferenceEntropy], 0, tol);
  EXPECT_NEAR(f[kImc1], -1, tol);               // (ln2 - 2 ln2) / ln2
  EXPECT_NEAR(f[kImc2], std::sqrt(0.75), tol);  // sqrt(1 - exp(-2 ln 2))
  EXPECT_NEAR(f[kIdn], 1 / (1 + d / L), tol);
  EXPECT_NEAR(f[kIdmn], 1 / (1 + d * d / (double(L) * L)), tol);
  EXPECT_NEAR(f[kAsm], 0.5, tol);
}

// Two levels that never differ along the offset: p(a,a) = p(b,b) = 1/2.
void expect_aligned(const double* f, int L, double g0, double tol) {
  const double a = g0, b = L - 1 + g0, ln2 = std::numbers::ln2;
  EXPECT_NEAR(f[kAutocorrelation], (a * a + b * b) / 2, tol);
  EXPECT_NEAR(f[kContrast], 0, tol);
  EXPECT_NEAR(f[kCorrelation], 1, tol);
  EXPECT_NEAR(f[kDissimilarity], 0, tol);
  EXPECT_NEAR(f[kEntropy], ln2, tol);
  EXPECT_NEAR(f[kHomogeneity], 1, tol);
  EXPECT_NEAR(f[kSumAverage], a + b, tol);
  EXPECT_NEAR(f[kSumVariance], (b - a) * (b - a), tol);  // i + j is 2a or 2b, each with 1/2
  EXPECT_NEAR(f[kSumEntropy], ln2, tol);
  EXPECT_NEAR(f[kDifferenceEntropy], 0, tol);
  EXPECT_NEAR(f[kImc1], -1, tol);
  EXPECT_NEAR(f[kImc2], std::sqrt(0.75), tol);
  EXPECT_NEAR(f[kIdn], 1, tol);
}

LevelBatch stripes(int L, int h, int w) {  // vertical stripes one pixel wide
  LevelBatch b{1, h, w, L, std::vector<uint8_t>(size_t(h) * w)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) b.pixels[size_t(y) * w + x] = x % 2 ? uint8_t(L - 1) : 0;
  return b;
}

LevelBatch checkerboard(int L, int h, int w) {
  LevelBatch b{1, h, w, L, std::vector<uint8_t>(size_t(h) * w)};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) b.pixels[size_t(y) * w + x] = (x + y) % 2 ? uint8_t(L - 1) : 0;
  return b;
}

TEST(GlcmCpu, StripesClosedForm) {
  const int L = 8;
  GlcmOptions o{{{1, 0}, {0, 1}}, true, false};  // across, then along the stripes
  auto f = features_cpu(glcm_cpu(stripes(L, 6, 10), o), L, paper_conventions());
  expect_alternating(f.data(), L, 1, 1e-12);
  expect_aligned(f.data() + kFeatureCount, L, 1, 1e-12);
}

TEST(GlcmCpu, CheckerboardClosedForm) {
  // 9 x 9: the diagonal offsets see 32 pairs of each colour, so p(a,a) = p(b,b) = 1/2 exactly.
  const int L = 256;
  GlcmOptions o{{{1, 0}, {0, 1}, {1, 1}, {-1, 1}}, true, false};
  auto f = features_cpu(glcm_cpu(checkerboard(L, 9, 9), o), L, skimage_conventions());
  for (int m : {0, 1}) {
    // skimage's homogeneity and energy differ: 1/(1+d^2), sqrt(ASM). Check them, then the rest.
    const double* r = f.data() + m * kFeatureCount;
    EXPECT_NEAR(r[kHomogeneity], 1 / (1 + 255.0 * 255.0), 1e-12);
    EXPECT_NEAR(r[kEnergy], std::sqrt(0.5), 1e-12);
    std::vector<double> row(r, r + kFeatureCount);
    row[kHomogeneity] = 1 / 256.0;
    row[kEnergy] = 0.5;
    expect_alternating(row.data(), L, 0, 1e-9);
  }
  for (int m : {2, 3}) expect_aligned(f.data() + m * kFeatureCount, L, 0, 1e-9);
}

TEST(GlcmCpu, AlternativeConventions) {
  const int L = 8;
  GlcmOptions o{{{1, 0}}, true, false};
  auto p = glcm_cpu(stripes(L, 4, 6), o);
  Conventions c = paper_conventions();
  c.log_base = 2;
  auto f = features_cpu(p, L, c);
  EXPECT_NEAR(f[kEntropy], 1.0, 1e-12);  // one bit
  EXPECT_NEAR(f[kImc2], std::sqrt(1 - std::exp(-2.0)),
              1e-12);  // MI = 1 bit, Haralick's exp as written
  c = paper_conventions();
  c.correlation = Conventions::Correlation::Variance;  // 002's Eq. 3 with Eq. 5 read literally
  f = features_cpu(p, L, c);
  EXPECT_NEAR(f[kCorrelation], -(49.0 / 4) / ((49.0 / 4) * (49.0 / 4)), 1e-12);
  // Haralick's printed sum variance centres on the sum entropy (0 here): sum (k - 0)^2 p_{x+y}.
  c = paper_conventions();
  c.sum_variance = Conventions::SumVariance::AboutSumEntropy;
  f = features_cpu(p, L, c);
  EXPECT_NEAR(f[kSumVariance], 9.0 * 9.0, 1e-12);  // i + j = 1 + 8 always
}

TEST(GlcmCpu, TilesAndQuantisation) {
  std::vector<uint8_t> raw = {0, 63, 64, 127, 128, 191, 192, 255};
  auto q = quantize_u8(raw, 1, 2, 4, 4);
  EXPECT_EQ(q.pixels, (std::vector<uint8_t>{0, 0, 1, 1, 2, 2, 3, 3}));
  std::vector<float> fl = {0.0f, 0.2499f, 0.25f, 0.5f, 0.75f, 0.999f, 1.0f, 0.9f};
  auto qf = quantize_float(fl, 2, 2, 2, 4);
  EXPECT_EQ(qf.pixels, (std::vector<uint8_t>{0, 0, 1, 2, 3, 3, 3, 3}));
  LevelBatch img{1, 4, 6, 4, std::vector<uint8_t>(24)};
  for (int k = 0; k < 24; ++k) img.pixels[k] = uint8_t(k % 4);
  auto t = tiles_of(img, 2, 3);  // 2 x 2 tiles
  ASSERT_EQ(t.count, 4u);
  EXPECT_EQ(t.pixels[0], img.pixels[0]);
  EXPECT_EQ(t.pixels[6], img.pixels[3]);    // second tile starts at column 3
  EXPECT_EQ(t.pixels[12], img.pixels[12]);  // third tile starts at row 2
  EXPECT_THROW(tiles_of(img, 5, 1), std::invalid_argument);
}

TEST(GlcmCpu, BadInputIsRejected) {
  std::vector<float> nan = {0.1f, std::nanf(""), 0.2f, 0.3f};
  EXPECT_THROW(quantize_float(nan, 1, 2, 2, 8), std::invalid_argument);
  std::vector<float> big = {0.1f, 1.5f, 0.2f, 0.3f};
  EXPECT_THROW(quantize_float(big, 1, 2, 2, 8), std::invalid_argument);
  std::vector<uint8_t> px(4, 1);
  EXPECT_THROW(quantize_u8(px, 1, 2, 2, 1), std::invalid_argument);
  EXPECT_THROW(quantize_u8(px, 1, 2, 2, 257), std::invalid_argument);
  EXPECT_THROW(quantize_u8(px, 1, 3, 2, 8), std::invalid_argument);  // wrong shape
  LevelBatch b{1, 2, 2, 4, px};
  EXPECT_THROW(glcm_cpu(b, GlcmOptions{{{0, 0}}, false, false}), std::invalid_argument);
  EXPECT_THROW(glcm_cpu(b, GlcmOptions{{{2, 0}}, false, false}), std::invalid_argument);
  EXPECT_THROW(glcm_cpu(b, GlcmOptions{{}, false, false}), std::invalid_argument);
  b.pixels[0] = 4;  // >= levels
  EXPECT_THROW(glcm_cpu(b, GlcmOptions{}), std::invalid_argument);
  EXPECT_THROW(parse_features("contrast,bogus"), std::invalid_argument);
  EXPECT_EQ(parse_features("Contrast,ASM,sum-entropy"),
            (std::vector<int>{kContrast, kAsm, kSumEntropy}));
  EXPECT_EQ(parse_features("all").size(), 20u);
}

}  // namespace
}  // namespace vkt::texture
