// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/road_profile.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace vkt::spectral {

namespace {

void require_finite(std::span<const double> v, const std::string& what) {
  if (v.empty()) throw std::invalid_argument(what + ": no samples");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]))
      throw std::invalid_argument(what + ": sample " + std::to_string(i) + " is not finite");
  }
}

void require_rate(double r, const std::string& what) {
  if (!(r > 0) || !std::isfinite(r))
    throw std::invalid_argument(what + " must be a positive number");
}

// One pass of a biquad (direct form II transposed).
void biquad(std::vector<double>& v, const double b[3], const double a[3]) {
  double z1 = 0, z2 = 0;
  // Start in the steady state of a constant input v[0] (no start-up transient).
  double dc = (b[0] + b[1] + b[2]) / (1 + a[1] + a[2]);
  z1 = v[0] * dc - b[0] * v[0];
  z2 = v[0] * (b[2] - a[2] * dc);
  for (double& x : v) {
    double y = b[0] * x + z1;
    z1 = b[1] * x - a[1] * y + z2;
    z2 = b[2] * x - a[2] * y;
    x = y;
  }
}

}  // namespace

std::vector<double> lowpass_zero_phase(std::span<const double> v, double rate_hz,
                                       double cutoff_hz) {
  require_finite(v, "low-pass");
  require_rate(rate_hz, "low-pass: rate");
  if (!(cutoff_hz > 0) || !(cutoff_hz < rate_hz / 2)) {
    throw std::invalid_argument("low-pass: cut-off must lie in (0, rate/2)");
  }
  // Bilinear transform with pre-warping.
  const double k = std::tan(std::numbers::pi * cutoff_hz / rate_hz), q = std::numbers::sqrt2 / 2;
  const double norm = 1 / (1 + k / q + k * k);
  const double b[3] = {k * k * norm, 2 * k * k * norm, k * k * norm};
  const double a[3] = {1, 2 * (k * k - 1) * norm, (1 - k / q + k * k) * norm};
  const size_t pad = std::min<size_t>(v.size() * 4, size_t(3 * rate_hz / cutoff_hz) + 1);
  std::vector<double> w(pad, v.front());
  w.insert(w.end(), v.begin(), v.end());
  w.insert(w.end(), pad, v.back());
  biquad(w, b, a);
  std::reverse(w.begin(), w.end());
  biquad(w, b, a);
  std::reverse(w.begin(), w.end());
  return std::vector<double>(w.begin() + long(pad), w.begin() + long(pad + v.size()));
}

std::vector<double> displacement(std::span<const double> speed, double speed_rate_hz,
                                 size_t samples, double rate_hz) {
  require_finite(speed, "speed");
  require_rate(speed_rate_hz, "speed rate");
  require_rate(rate_hz, "sensor rate");
  std::vector<double> x(samples, 0.0);
  auto speed_at = [&](size_t j) {
    double idx = std::round(double(j) / rate_hz * speed_rate_hz);
    return std::abs(speed[size_t(std::clamp(idx, 0.0, double(speed.size() - 1)))]);
  };
  double prev = samples ? speed_at(0) : 0;
  for (size_t j = 1; j < samples; ++j) {
    double cur = speed_at(j);
    x[j] = x[j - 1] + 0.5 * (prev + cur) / rate_hz;
    prev = cur;
  }
  return x;
}

std::vector<double> resample_uniform(std::span<const double> x, std::span<const double> y,
                                     double x0, double dx, size_t count) {
  if (x.size() != y.size() || x.empty())
    throw std::invalid_argument("resample: x and y differ in length or are empty");
  // Slope at sample i from its neighbours (Catmull-Rom on non-uniform abscissae); where x
  // repeats (a stop) the nearest distinct neighbours are used.
  auto slope = [&](size_t i, size_t lo, size_t hi) {
    return x[hi] > x[lo] ? (y[hi] - y[lo]) / (x[hi] - x[lo]) : 0.0;
  };
  std::vector<double> out(count);
  size_t i = 0;
  for (size_t j = 0; j < count; ++j) {
    double target = x0 + double(j) * dx;
    // Last sample at or before target whose successor lies beyond it.
    while (i + 1 < x.size() && x[i + 1] <= target) ++i;
    if (target <= x[0]) {
      out[j] = y[0];
    } else if (i + 1 >= x.size()) {
      out[j] = y.back();
    } else {
      // Cubic Hermite on [x[i], x[i+1]] (width > 0): linear interpolation would attenuate
      // short wavelengths (power by (1 - cos(2 pi n dx)) / 3 on average).
      double h = x[i + 1] - x[i], t = (target - x[i]) / h;
      double m0 = i > 0 ? slope(i, i - 1, i + 1) : (y[i + 1] - y[i]) / h;
      double m1 = i + 2 < x.size() ? slope(i + 1, i, i + 2) : (y[i + 1] - y[i]) / h;
      double t2 = t * t, t3 = t2 * t;
      out[j] = (2 * t3 - 3 * t2 + 1) * y[i] + (t3 - 2 * t2 + t) * h * m0 +
               (-2 * t3 + 3 * t2) * y[i + 1] + (t3 - t2) * h * m1;
    }
  }
  return out;
}

RoadSegments road_profile_segments(std::span<const double> accel, double rate_hz,
                                   std::span<const double> speed, double speed_rate_hz,
                                   const RoadProfileOptions& o) {
  require_finite(accel, "acceleration");
  require_finite(speed, "speed");
  require_rate(rate_hz, "acceleration rate");
  require_rate(speed_rate_hz, "speed rate");
  if (!(o.segment_m > 0) || !std::isfinite(o.segment_m))
    throw std::invalid_argument("segment length must be a positive number");
  if (o.samples_per_segment < 2) throw std::invalid_argument("a segment needs at least 2 samples");
  if (speed.size() < 2) throw std::invalid_argument("speed: need at least 2 samples");
  const double accel_s = double(accel.size() - 1) / rate_hz,
               speed_s = double(speed.size()) / speed_rate_hz;
  if (speed_s + 1e-9 < accel_s) {
    throw std::invalid_argument("the speed covers " + std::to_string(speed_s) +
                                " s but the acceleration " + std::to_string(accel_s) + " s");
  }
  double speed_cutoff = std::min(o.speed_cutoff_hz, 0.45 * speed_rate_hz);
  auto y = quarter_car_inverse(o.car, accel, rate_hz, o.highpass_hz);
  auto v = lowpass_zero_phase(speed, speed_rate_hz, speed_cutoff);
  auto x = displacement(v, speed_rate_hz, accel.size(), rate_hz);
  RoadSegments seg;
  seg.distance = x.back();
  seg.samples = o.samples_per_segment;
  seg.dx = o.segment_m / double(o.samples_per_segment);
  seg.count = size_t(std::floor(seg.distance / o.segment_m + 1e-9));
  if (seg.count == 0) {
    throw std::invalid_argument("the drive covers " + std::to_string(seg.distance) +
                                " m, less than one segment of " + std::to_string(o.segment_m) +
                                " m");
  }
  auto uniform = resample_uniform(x, y, 0.0, seg.dx, seg.count * seg.samples);
  seg.heights.assign(uniform.begin(), uniform.end());
  return seg;
}

}  // namespace vkt::spectral
