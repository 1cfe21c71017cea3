// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/road_models.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "host/spectral/iso8608.h"
#include "host/spectral/quarter_car.h"

namespace vkt::fusion {
namespace {}  // namespace

double iso8608_gd(int class_index) {
  if (class_index < 0 || class_index > 7)
    throw std::invalid_argument("ISO 8608 class must be A..H");
  return 16e-6 * std::pow(4.0, class_index);
}

std::vector<double> iso8608_profile(size_t count, double dx, double gd_n0, double n_lo,
                                    std::mt19937_64& rng) {
  if (count < 2 || !(dx > 0) || !(gd_n0 >= 0))
    throw std::invalid_argument("iso8608_profile: bad arguments");
  spectral::RoadSpec spec;  // host/spectral's synthesis: Gd(n0) (n/n0)^-2, random phases
  spec.gd_n0 = gd_n0;
  spec.n_min = n_lo;
  std::vector<double> out = spectral::synthesize_road(spec, double(count) * dx, dx, rng());
  out.resize(count, out.empty() ? 0.0 : out.back());
  return out;
}

std::complex<double> QuarterCar::body_accel_response(double f) const {
  // Laplace-domain transfer function Zs/Zr of the two-mass model, times s^2.
  std::complex<double> s(0.0, 2.0 * std::numbers::pi * f);
  std::complex<double> susp = ks + cs * s;   // suspension force per unit relative displacement
  std::complex<double> body = s * s + susp;  // zs (s^2 + susp) = susp zu
  std::complex<double> wheel = mu * s * s + susp + kt;  // zu (mu s^2 + susp + kt) = susp zs + kt zr
  // zs = susp zu / body;  zu (wheel - susp^2 / body) = kt zr
  std::complex<double> zu_per_zr = kt / (wheel - susp * susp / body);
  std::complex<double> zs_per_zr = susp * zu_per_zr / body;
  return s * s * zs_per_zr;
}

std::vector<double> quarter_car_forward(const QuarterCar& c, std::span<const double> road,
                                        double dt, std::vector<double>* body_height) {
  // state: zs, vs, zu, vu
  auto deriv = [&](const double* x, double zr, double* d) {
    double f = c.ks * (x[2] - x[0]) + c.cs * (x[3] - x[1]);
    d[0] = x[1];
    d[1] = f;
    d[2] = x[3];
    d[3] = (-f + c.kt * (zr - x[2])) / c.mu;
  };
  std::vector<double> acc(road.size());
  if (body_height) body_height->assign(road.size(), 0.0);
  if (road.empty()) return acc;
  double x[4] = {road[0], 0, road[0], 0};
  for (size_t i = 0; i < road.size(); ++i) {
    double k1[4], k2[4], k3[4], k4[4], t[4];
    double z0 = road[i], z1 = i + 1 < road.size() ? road[i + 1] : road[i], zm = 0.5 * (z0 + z1);
    deriv(x, z0, k1);
    acc[i] = k1[1];
    if (body_height) (*body_height)[i] = x[0];
    for (int j = 0; j < 4; ++j) t[j] = x[j] + 0.5 * dt * k1[j];
    deriv(t, zm, k2);
    for (int j = 0; j < 4; ++j) t[j] = x[j] + 0.5 * dt * k2[j];
    deriv(t, zm, k3);
    for (int j = 0; j < 4; ++j) t[j] = x[j] + dt * k3[j];
    deriv(t, z1, k4);
    for (int j = 0; j < 4; ++j) x[j] += dt / 6.0 * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]);
  }
  return acc;
}

std::vector<double> quarter_car_inverse(const QuarterCar& car, std::span<const double> accel,
                                        double fs, double f_lo) {
  spectral::QuarterCar c;  // host/spectral's inverse (same golden-car parameters)
  c.ks = car.ks;
  c.kt = car.kt;
  c.cs = car.cs;
  c.mu = car.mu;
  return spectral::quarter_car_inverse(c, accel, fs, f_lo);
}

void lowpass_zero_phase(std::vector<double>& y, double fs, double f_c) {
  if (!(f_c > 0) || !(f_c < 0.5 * fs))
    throw std::invalid_argument("lowpass: cut-off outside (0, fs/2)");
  if (y.size() < 2) return;
  double k = std::tan(std::numbers::pi * f_c / fs);
  for (double q : {0.54119610, 1.30656296}) {  // 1 / (2 cos) of the 4th-order Butterworth poles
    double norm = 1.0 / (1.0 + k / q + k * k);
    double b0 = k * k * norm, b1 = 2 * b0, b2 = b0, a1 = 2 * (k * k - 1) * norm,
           a2 = (1 - k / q + k * k) * norm;
    for (int pass = 0; pass < 2; ++pass) {
      double x1 = y.front(), x2 = y.front(), y1 = y.front(), y2 = y.front();  // start settled
      for (double& v : y) {
        double out = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
        x2 = x1;
        x1 = v;
        y2 = y1;
        y1 = out;
        v = out;
      }
      std::reverse(y.begin(), y.end());
    }
  }
}

std::vector<double> displacement_from_speed(std::span<const double> gps_t,
                                            std::span<const float> gps_v, std::span<const double> t,
                                            int smooth) {
  if (gps_t.size() != gps_v.size() || gps_t.empty())
    throw std::invalid_argument("speed: empty or mismatched");
  std::vector<double> v(gps_v.size());
  int h = std::max(0, smooth / 2);
  for (size_t i = 0; i < v.size(); ++i) {
    size_t a = i >= size_t(h) ? i - h : 0, b = std::min(v.size() - 1, i + h);
    double s = 0;
    for (size_t j = a; j <= b; ++j) s += std::fabs(double(gps_v[j]));
    v[i] = s / double(b - a + 1);
  }
  std::vector<double> x(t.size(), 0.0);
  size_t j = 0;
  double prev_v = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    while (j + 1 < gps_t.size() && std::fabs(gps_t[j + 1] - t[i]) <= std::fabs(gps_t[j] - t[i]))
      ++j;
    double vi = v[j];
    if (i > 0) x[i] = x[i - 1] + 0.5 * (vi + prev_v) * (t[i] - t[i - 1]);
    prev_v = vi;
  }
  return x;
}

}  // namespace vkt::fusion
