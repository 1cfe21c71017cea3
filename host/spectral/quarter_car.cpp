// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/quarter_car.h"

#include <array>
#include <bit>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/FFT>

namespace vkt::spectral {

void QuarterCar::validate() const {
  for (double v : {ks, kt, cs, mu}) {
    if (!(v > 0) || !std::isfinite(v))
      throw std::invalid_argument("quarter car: parameters must be positive numbers");
  }
}

std::complex<double> body_acceleration_response(const QuarterCar& c, double f_hz) {
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz), s2 = s * s;
  const std::complex<double> b = c.cs * s + c.ks;
  return c.kt * b * s2 / ((s2 + b) * (c.mu * s2 + c.kt) + b * s2);
}

std::complex<double> suspension_stroke_response(const QuarterCar& c, double f_hz) {
  const std::complex<double> s(0.0, 2.0 * std::numbers::pi * f_hz), s2 = s * s;
  const std::complex<double> b = c.cs * s + c.ks;
  return -c.kt * s2 / ((s2 + b) * (c.mu * s2 + c.kt) + b * s2);
}

QuarterCarStateSpace quarter_car_state_space(const QuarterCar& c) {
  c.validate();
  return {{0, 1, 0, 0,                //
           -c.ks, -c.cs, c.ks, c.cs,  //
           0, 0, 0, 1,                //
           c.ks / c.mu, c.cs / c.mu, -(c.ks + c.kt) / c.mu, -c.cs / c.mu},
          {0, 0, 0, c.kt / c.mu}};
}

namespace {

void check_signal(std::span<const double> v, double rate_hz, const char* what) {
  if (v.size() < 2) throw std::invalid_argument(std::string(what) + ": need at least 2 samples");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz))
    throw std::invalid_argument(std::string(what) + ": rate must be a positive number");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw std::invalid_argument(std::string(what) + ": sample " + std::to_string(i) +
                                  " is not finite");
    }
  }
}

using State = std::array<double, 4>;  // zs, vs, zu, vu

State derivative(const QuarterCar& c, const State& x, double zr) {
  double fs = c.ks * (x[0] - x[2]) + c.cs * (x[1] - x[3]);  // suspension force / ms
  return {x[1], -fs, x[3], (fs + c.kt * (zr - x[2])) / c.mu};
}

}  // namespace

std::vector<State> quarter_car_states(const QuarterCar& car, std::span<const double> road,
                                      double rate_hz, State start, int substeps) {
  car.validate();
  check_signal(road, rate_hz, "quarter car forward");
  if (substeps < 1) throw std::invalid_argument("quarter car forward: substeps must be >= 1");
  const double h = 1.0 / (rate_hz * substeps);
  State x = start;
  std::vector<State> states(road.size());
  states[0] = x;
  for (size_t i = 1; i < road.size(); ++i) {
    for (int j = 0; j < substeps; ++j) {
      auto zr = [&](double t) { return road[i - 1] + (road[i] - road[i - 1]) * t; };  // t in [0, 1]
      double t0 = double(j) / substeps, th = (j + 0.5) / substeps, t1 = double(j + 1) / substeps;
      State k1 = derivative(car, x, zr(t0)), s = x;
      for (int q = 0; q < 4; ++q) s[q] = x[q] + 0.5 * h * k1[q];
      State k2 = derivative(car, s, zr(th));
      for (int q = 0; q < 4; ++q) s[q] = x[q] + 0.5 * h * k2[q];
      State k3 = derivative(car, s, zr(th));
      for (int q = 0; q < 4; ++q) s[q] = x[q] + h * k3[q];
      State k4 = derivative(car, s, zr(t1));
      for (int q = 0; q < 4; ++q) x[q] += h / 6.0 * (k1[q] + 2 * k2[q] + 2 * k3[q] + k4[q]);
    }
    states[i] = x;
  }
  return states;
}

std::vector<double> quarter_car_forward(const QuarterCar& car, std::span<const double> road,
                                        double rate_hz, int substeps) {
  check_signal(road, rate_hz, "quarter car forward");
  const std::vector<State> states =
      quarter_car_states(car, road, rate_hz, {road[0], 0.0, road[0], 0.0}, substeps);
  std::vector<double> accel(road.size());
  for (size_t i = 0; i < road.size(); ++i) {
    const State& s = states[i];
    accel[i] = -(car.ks * (s[0] - s[2]) + car.cs * (s[1] - s[3]));
  }
  return accel;
}

std::vector<double> quarter_car_inverse(const QuarterCar& car, std::span<const double> accel,
                                        double rate_hz, double highpass_hz) {
  car.validate();
  check_signal(accel, rate_hz, "quarter car inverse");
  if (!(highpass_hz > 0) || !(highpass_hz < rate_hz / 2)) {
    throw std::invalid_argument("quarter car inverse: high-pass cut-off must lie in (0, rate/2)");
  }
  const size_t n = std::bit_ceil(2 * accel.size());
  double mean = 0;
  for (double a : accel) mean += a;
  mean /= double(accel.size());
  std::vector<double> padded(n, 0.0);
  for (size_t i = 0; i < accel.size(); ++i) padded[i] = accel[i] - mean;  // a car's mean accel is 0
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, padded);
  for (size_t k = 0; k < n; ++k) {
    size_t kk = k <= n / 2 ? k : n - k;
    double f = double(kk) * rate_hz / double(n);
    if (f < highpass_hz) {
      spec[k] = 0;
      continue;
    }
    std::complex<double> h = body_acceleration_response(car, f);
    spec[k] /= k <= n / 2 ? h : std::conj(h);
  }
  std::vector<std::complex<double>> road;
  fft.inv(road, spec);
  std::vector<double> out(accel.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = road[i].real();
  return out;
}

}  // namespace vkt::spectral
