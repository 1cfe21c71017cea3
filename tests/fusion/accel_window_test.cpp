// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/accel_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <random>

#include "tests/support/vk_test.h"

namespace vkt::fusion {
namespace {

std::vector<double> sine(size_t n, double amplitude, double f_hz, double rate, double offset = 0,
                         double drift = 0) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i)
    v[i] =
        offset + drift * double(i) + amplitude * std::sin(2 * std::numbers::pi * f_hz * i / rate);
  return v;
}

size_t index_of(const std::vector<std::string>& names, const std::string& name) {
  return size_t(std::find(names.begin(), names.end(), name) - names.begin());
}

TEST(AccelWindow, NamesTheFeaturesAndHasNoLength) {
  auto names = window_feature_names();
  EXPECT_EQ(names.size(), window_features(sine(100, 1, 3, 50)).size());
  EXPECT_EQ(names.size(), 25u + 24u + 16u + 81u + 81u);
  WindowFeatureOptions plain;
  plain.patterns = false;
  EXPECT_EQ(window_feature_names(plain).size(), 25u + 24u);
  EXPECT_EQ(window_features(sine(100, 1, 3, 50), plain).size(), 25u + 24u);
  EXPECT_EQ(names[49], "sax8_aa");
  EXPECT_EQ(names[49 + 16 + 80], "sax16_cccc");
  for (const char* required : {"std", "peak_to_peak", "skewness", "kurtosis", "max_jerk"})
    EXPECT_LT(index_of(names, required), names.size()) << required;
  for (const auto& n : names) EXPECT_EQ(n.find("length"), std::string::npos) << n;
}

// The statistics' definitions against a direct computation on the least-squares detrended
// signal, and a stationary sine's features the same at 100 and 300 samples.
TEST(AccelWindow, SineStatisticsAreKnownAndIndependentOfLength) {
  const double A = 2, f = 2.5, rate = 50;
  auto names = window_feature_names();
  std::vector<std::vector<float>> rows;
  for (size_t n : {100u, 300u}) {
    auto a = sine(n, A, f, rate, 9.81, 0.001);  // gravity and a drift removed by the detrend
    double mt = (n - 1) / 2.0, ma = 0, stt = 0, sta = 0;
    for (double v : a) ma += v / n;
    for (size_t i = 0; i < n; ++i) stt += (i - mt) * (i - mt), sta += (i - mt) * (a[i] - ma);
    std::vector<double> d(n);
    for (size_t i = 0; i < n; ++i) d[i] = a[i] - ma - sta / stt * (i - mt);
    double m2 = 0, m4 = 0, jerk = 0;
    for (size_t i = 0; i < n; ++i) m2 += d[i] * d[i] / n, m4 += std::pow(d[i], 4) / n;
    for (size_t i = 0; i + 1 < n; ++i) jerk = std::max(jerk, std::fabs(d[i + 1] - d[i]) * rate);
    auto x = window_features(a);
    const auto [lo, hi] = std::minmax_element(d.begin(), d.end());
    EXPECT_NEAR(x[index_of(names, "std")], std::sqrt(m2), 1e-5) << n;
    EXPECT_NEAR(x[index_of(names, "peak_to_peak")], *hi - *lo, 1e-5) << n;
    EXPECT_NEAR(x[index_of(names, "kurtosis")], m4 / (m2 * m2) - 3, 1e-5) << n;
    EXPECT_NEAR(x[index_of(names, "max_jerk")], jerk, 1e-4) << n;
    EXPECT_NEAR(x[index_of(names, "std")], A / std::sqrt(2.0), 0.05) << n;
    EXPECT_NEAR(x[index_of(names, "zero_crossing_rate")], 2 * f, 0.3) << n;
    size_t best = 0;  // the PSD's largest band holds the sine
    for (size_t b = 1; b < 25; ++b)
      if (x[b] > x[best]) best = b;
    EXPECT_EQ(best, 2u) << n;  // [2, 3) Hz
    rows.push_back(x);
  }
  EXPECT_NEAR(rows[0][index_of(names, "std")], rows[1][index_of(names, "std")], 0.05);
}

TEST(AccelWindow, BadWindowsGetAClearError) {
  EXPECT_THROW(window_features(sine(7, 1, 1, 50)), std::invalid_argument);
  auto v = sine(50, 1, 1, 50);
  v[10] = NAN;
  try {
    window_features(v);
    FAIL() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 11 is not finite"), std::string::npos);
  }
}

// The bag of symbolic patterns (accel_window.h): per scale, the shares of the words.
struct PatternShares {
  std::map<std::string, double> sax8, sax16, sax32;
};

PatternShares pattern_shares(const std::vector<double>& window) {
  auto names = window_feature_names();
  auto x = window_features(window);
  PatternShares p;
  for (size_t i = 0; i < names.size(); ++i) {
    const std::string& n = names[i];
    if (n.rfind("sax8_", 0) == 0) p.sax8[n.substr(5)] = x[i];
    if (n.rfind("sax16_", 0) == 0) p.sax16[n.substr(6)] = x[i];
    if (n.rfind("sax32_", 0) == 0) p.sax32[n.substr(6)] = x[i];
  }
  return p;
}

double total(const std::map<std::string, double>& shares) {
  double t = 0;
  for (const auto& [word, share] : shares) t += share;
  return t;
}

std::string mirrored(std::string word, char last_letter) {
  for (char& c : word) c = char('a' + (last_letter - c));
  return word;
}

TEST(AccelWindow, PatternSharesSumToOneAndAFlatWindowSpellsTheMiddle) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(9.81, 0.5);
  std::vector<double> w(100);
  for (double& v : w) v = noise(rng);
  PatternShares p = pattern_shares(w);
  EXPECT_NEAR(total(p.sax8), 1.0, 1e-6);
  EXPECT_NEAR(total(p.sax16), 1.0, 1e-6);
  EXPECT_NEAR(total(p.sax32), 1.0, 1e-6);
  // 20 samples: no subsequence of 32, so that scale is all zeros.
  PatternShares short_window = pattern_shares(std::vector<double>(w.begin(), w.begin() + 20));
  EXPECT_NEAR(total(short_window.sax16), 1.0, 1e-6);
  EXPECT_EQ(total(short_window.sax32), 0.0);
  // A straight line is flat once detrended: every segment mean is 0, the second letter.
  std::vector<double> ramp(64);
  for (size_t i = 0; i < ramp.size(); ++i) ramp[i] = 9.81 + 0.01 * double(i);
  PatternShares flat = pattern_shares(ramp);
  EXPECT_EQ(flat.sax8["bb"], 1.0f);
  EXPECT_EQ(flat.sax16["bbbb"], 1.0f);
  EXPECT_EQ(flat.sax32["bbbb"], 1.0f);
}

// Negating the signal swaps low and high letters; reversing it in time reverses every word
// (the least-squares detrend commutes with both). Noise has no breakpoint ties.
TEST(AccelWindow, PatternsMirrorUnderNegationAndReverseInTime) {
  std::mt19937 rng(12);
  std::normal_distribution<double> noise(0, 1);
  std::vector<double> w(150), negated(150), reversed(150);
  for (size_t i = 0; i < w.size(); ++i) w[i] = noise(rng) + 0.3 * std::sin(0.2 * double(i));
  for (size_t i = 0; i < w.size(); ++i) negated[i] = -w[i], reversed[w.size() - 1 - i] = w[i];
  PatternShares p = pattern_shares(w), n = pattern_shares(negated), r = pattern_shares(reversed);
  for (const auto& [word, share] : p.sax8) {
    EXPECT_NEAR(n.sax8[mirrored(word, 'd')], share, 1e-6) << word;
    EXPECT_NEAR(r.sax8[std::string(word.rbegin(), word.rend())], share, 1e-6) << word;
  }
  for (const auto& [word, share] : p.sax16) {
    EXPECT_NEAR(n.sax16[mirrored(word, 'c')], share, 1e-6) << word;
    EXPECT_NEAR(r.sax16[std::string(word.rbegin(), word.rend())], share, 1e-6) << word;
  }
  double spread = 0;  // and the words are not all one
  for (const auto& [word, share] : p.sax16) spread = std::max(spread, share);
  EXPECT_LT(spread, 0.2);
}

TEST(AccelWindow, ReadsCsvWithAHeader) {
  const std::string dir = test::temp_dir("accel_window_csv");
  {
    std::ofstream f(dir + "/w.csv");
    f << "acc_z\n9.8\n9.9\n10.1\n";
  }
  EXPECT_EQ(read_window(dir + "/w.csv"), (std::vector<double>{9.8, 9.9, 10.1}));
  {
    std::ofstream f(dir + "/bad.csv");
    f << "acc_z\n9.8\nx\n";
  }
  EXPECT_THROW(read_window(dir + "/bad.csv"), std::runtime_error);
}

}  // namespace
}  // namespace vkt::fusion
