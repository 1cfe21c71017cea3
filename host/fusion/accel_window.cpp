// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/accel_window.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "host/fusion/sensor_features.h"
#include "host/io/npy.h"

namespace vkt::fusion {

namespace {

const char* const kTimeFeatures[] = {"std",
                                     "peak_to_peak",
                                     "skewness",
                                     "kurtosis",
                                     "max_jerk",
                                     "rms_jerk",
                                     "max",
                                     "min",
                                     "mean_abs",
                                     "crest_factor",
                                     "zero_crossing_rate",
                                     "share_above_2std",
                                     "p05",
                                     "p25",
                                     "p50",
                                     "p75",
                                     "p95",
                                     "jerk_skewness",
                                     "jerk_kurtosis",
                                     "autocorr_1",
                                     "autocorr_2",
                                     "autocorr_3",
                                     "autocorr_5",
                                     "autocorr_8"};
constexpr size_t kLags[] = {1, 2, 3, 5, 8};

// The bag of symbolic patterns' scales (accel_window.h): subsequence width, segments, letters.
struct PatternScale {
  size_t width, segments, letters;
};
constexpr PatternScale kPatternScales[] = {{8, 2, 4}, {16, 4, 3}, {32, 4, 3}};

// Breakpoints that cut the standard normal into `letters` equally likely parts.
std::vector<double> normal_breakpoints(size_t letters) {
  if (letters == 3) return {-0.4307272992954576, 0.4307272992954576};
  if (letters == 4) return {-0.6744897501960817, 0.0, 0.6744897501960817};
  throw std::logic_error("pattern alphabet of " + std::to_string(letters) + " letters");
}

size_t power(size_t base, size_t exponent) {
  size_t p = 1;
  while (exponent--) p *= base;
  return p;
}

// Least-squares line removed (spectrum.h's linear detrend, in double).
std::vector<double> detrended(std::span<const double> a) {
  const size_t n = a.size();
  double mt = (n - 1) / 2.0, ma = 0, stt = 0, sta = 0;
  for (double v : a) ma += v;
  ma /= double(n);
  for (size_t i = 0; i < n; ++i) {
    stt += (i - mt) * (i - mt);
    sta += (i - mt) * (a[i] - ma);
  }
  const double slope = sta / stt;
  std::vector<double> d(n);
  for (size_t i = 0; i < n; ++i) d[i] = a[i] - ma - slope * (double(i) - mt);
  return d;
}

std::vector<double> time_statistics(const std::vector<double>& d, double rate) {
  const size_t n = d.size();
  double m2 = 0, m3 = 0, m4 = 0, mean_abs = 0, lo = d[0], hi = d[0];
  for (double v : d) {  // the detrended mean is 0
    m2 += v * v, m3 += v * v * v, m4 += v * v * v * v, mean_abs += std::fabs(v);
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  m2 /= n, m3 /= n, m4 /= n, mean_abs /= n;
  const double sd = std::sqrt(m2);
  double max_jerk = 0, jerk2 = 0;
  size_t crossings = 0, above = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    const double j = (d[i + 1] - d[i]) * rate;
    max_jerk = std::max(max_jerk, std::fabs(j));
    jerk2 += j * j;
    crossings += (d[i] < 0) != (d[i + 1] < 0);
  }
  for (double v : d) above += std::fabs(v) > 2 * sd;
  const double duration = double(n - 1) / rate;
  const bool flat = sd <= 0;
  // Jerk's shape: its own skewness and excess kurtosis about its mean.
  double jm = 0, j2 = 0, j3 = 0, j4 = 0;
  for (size_t i = 0; i + 1 < n; ++i) jm += (d[i + 1] - d[i]) * rate;
  jm /= double(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double e = (d[i + 1] - d[i]) * rate - jm;
    j2 += e * e, j3 += e * e * e, j4 += e * e * e * e;
  }
  j2 /= double(n - 1), j3 /= double(n - 1), j4 /= double(n - 1);
  const bool jflat = j2 <= 0;
  std::vector<double> extra;
  std::vector<double> sorted = d;
  std::sort(sorted.begin(), sorted.end());
  for (double q : {0.05, 0.25, 0.5, 0.75, 0.95}) {  // numpy's percentile (linear)
    const double pos = q * double(n - 1);
    const size_t lo = size_t(pos);
    const double w = pos - double(lo);
    extra.push_back(sorted[lo] + (lo + 1 < n ? w * (sorted[lo + 1] - sorted[lo]) : 0.0));
  }
  extra.push_back(jflat ? 0 : j3 / std::pow(j2, 1.5));
  extra.push_back(jflat ? 0 : j4 / (j2 * j2) - 3);
  // Autocorrelation sum d[i] d[i+k] / sum d^2 at lags of k samples.
  for (size_t k : kLags) {
    double num = 0;
    for (size_t i = 0; i + k < n; ++i) num += d[i] * d[i + k];
    extra.push_back(flat ? 0 : num / (m2 * double(n)));
  }
  std::vector<double> stats = {sd,
                               hi - lo,
                               flat ? 0 : m3 / (sd * sd * sd),
                               flat ? 0 : m4 / (m2 * m2) - 3,
                               max_jerk,
                               std::sqrt(jerk2 / double(n - 1)),
                               hi,
                               lo,
                               mean_abs,
                               flat ? 0 : std::max(hi, -lo) / sd,
                               double(crossings) / duration,
                               double(above) / double(n)};
  stats.insert(stats.end(), extra.begin(), extra.end());
  return stats;
}

// The share of the subsequences of width w spelling each word (accel_window.h, "patterns"); z is
// the detrended signal over its standard deviation. Letter = the number of breakpoints strictly
// below the segment mean (numpy's searchsorted, side left).
std::vector<double> pattern_shares(const std::vector<double>& z, const PatternScale& scale) {
  const std::vector<double> cut = normal_breakpoints(scale.letters);
  std::vector<double> shares(power(scale.letters, scale.segments), 0.0);
  if (z.size() < scale.width) return shares;
  const size_t count = z.size() - scale.width + 1, part = scale.width / scale.segments;
  for (size_t start = 0; start < count; ++start) {
    size_t word = 0;
    for (size_t s = 0; s < scale.segments; ++s) {
      double mean = 0;
      for (size_t i = 0; i < part; ++i) mean += z[start + s * part + i];
      mean /= double(part);
      word = word * scale.letters +
             size_t(std::lower_bound(cut.begin(), cut.end(), mean) - cut.begin());
    }
    shares[word] += 1;
  }
  for (double& v : shares) v /= double(count);
  return shares;
}

// `scale` is the raw window's RMS: a detrended standard deviation below 1e-9 of it is rounding
// (a straight line), and the window counts as flat: every segment mean 0, the middle letters.
std::vector<double> pattern_features(const std::vector<double>& d, double scale) {
  double m2 = 0;
  for (double v : d) m2 += v * v;
  const double sd = std::sqrt(m2 / double(d.size()));
  std::vector<double> z(d.size(), 0.0);
  if (sd > 1e-9 * scale)
    for (size_t i = 0; i < d.size(); ++i) z[i] = d[i] / sd;
  std::vector<double> out;
  for (const PatternScale& scale : kPatternScales) {
    auto shares = pattern_shares(z, scale);
    out.insert(out.end(), shares.begin(), shares.end());
  }
  return out;
}

}  // namespace

std::vector<std::string> window_feature_names(const WindowFeatureOptions& o) {
  std::vector<std::string> names;
  for (size_t b = 0; b < o.grid.count(); ++b) {
    std::ostringstream s;
    s << "psd_db_" << o.grid.start + b * o.grid.step << "_" << o.grid.start + (b + 1) * o.grid.step
      << "_hz";
    names.push_back(s.str());
  }
  for (const char* t : kTimeFeatures) names.push_back(t);
  if (!o.patterns) return names;
  for (const PatternScale& scale : kPatternScales)
    for (size_t word = 0; word < power(scale.letters, scale.segments); ++word) {
      std::string spelling(scale.segments, 'a');
      for (size_t s = scale.segments, w = word; s-- > 0; w /= scale.letters)
        spelling[s] = char('a' + w % scale.letters);
      names.push_back("sax" + std::to_string(scale.width) + "_" + spelling);
    }
  return names;
}

std::vector<float> window_features(std::span<const double> a, const WindowFeatureOptions& o) {
  if (!(o.rate_hz > 0) || !std::isfinite(o.rate_hz))
    throw std::invalid_argument("window: rate must be a positive number");
  if (a.size() < 8)
    throw std::invalid_argument("window: " + std::to_string(a.size()) +
                                " samples, need at least 8");
  for (size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      throw std::invalid_argument("window: sample " + std::to_string(i + 1) + " is not finite");
  spectral::SpectrumOptions so;
  so.dx = 1.0 / o.rate_hz;  // "cycles per metre" of spectrum.h are Hz here
  so.detrend = spectral::Detrend::Linear;
  so.window = spectral::Window::Hann;
  std::vector<float> row(a.begin(), a.end());
  auto spec = spectral::spectrum_cpu(row, row.size(), so);
  auto bins = spectral::bin_spectrum_cpu(spec, row.size(), so.dx, o.grid);
  std::vector<float> out(bins.begin(), bins.end());
  flush_psd_rounding(out, out.size());
  psd_to_db(out);
  const std::vector<double> d = detrended(a);
  for (double v : time_statistics(d, o.rate_hz)) out.push_back(float(v));
  if (o.patterns) {
    double raw2 = 0;
    for (double v : a) raw2 += v * v;
    for (double v : pattern_features(d, std::sqrt(raw2 / double(a.size()))))
      out.push_back(float(v));
  }
  return out;
}

std::vector<double> read_window(const std::string& path) {
  auto ends_with = [&](const char* e) {
    const size_t n = std::strlen(e);
    return path.size() >= n && path.compare(path.size() - n, n, e) == 0;
  };
  std::vector<double> v;
  if (ends_with(".npy")) {
    io::NpyArray a = io::read_npy(path);
    if (a.shape.size() != 1) throw std::runtime_error(path + ": expected a 1-D array");
    for (size_t i = 0; i < a.count(); ++i) {
      if (a.dtype == "f8") {
        double d;
        std::memcpy(&d, a.bytes.data() + 8 * i, 8);
        v.push_back(d);
      } else if (a.dtype == "f4") {
        float f;
        std::memcpy(&f, a.bytes.data() + 4 * i, 4);
        v.push_back(f);
      } else {
        throw std::runtime_error(path + ": dtype " + a.dtype + ", expected f4 or f8");
      }
    }
    return v;
  }
  if (!ends_with(".csv") && !ends_with(".txt"))
    throw std::runtime_error(path + ": expected .csv, .txt or .npy");
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    if (line.find_first_not_of(" \t\r,") == std::string::npos) continue;
    size_t used = 0;
    double x;
    try {
      x = std::stod(line, &used);
    } catch (const std::exception&) {
      if (number == 1) continue;  // a header
      throw std::runtime_error(path + ": line " + std::to_string(number) + " is not a number");
    }
    if (line.find_first_not_of(" \t\r,", used) != std::string::npos)
      throw std::runtime_error(path + ": line " + std::to_string(number) +
                               " holds more than one value");
    v.push_back(x);
  }
  return v;
}

}  // namespace vkt::fusion
