#include "host/fusion/accel_window.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>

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
  EXPECT_EQ(names.size(), 25u + 24u);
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
