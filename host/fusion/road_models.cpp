#include "host/fusion/road_models.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

namespace vkt::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

size_t next_pow2(size_t n) {
  size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

// A uniform double in [0, 1) from 53 bits: the same on every standard library (unlike
// std::uniform_real_distribution, whose algorithm is unspecified).
double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

}  // namespace

double iso8608_gd(int class_index) {
  if (class_index < 0 || class_index > 7) throw std::invalid_argument("ISO 8608 class must be A..H");
  return 16e-6 * std::pow(4.0, class_index);
}

std::vector<double> iso8608_profile(size_t count, double dx, double gd_n0, double n_lo,
                                    std::mt19937_64& rng) {
  if (count < 2 || !(dx > 0) || !(gd_n0 >= 0)) throw std::invalid_argument("iso8608_profile: bad arguments");
  size_t n = next_pow2(count);
  double df = 1.0 / (double(n) * dx), n0 = 0.1;
  std::vector<std::complex<double>> spec(n / 2 + 1);
  for (size_t k = 1; k < spec.size(); ++k) {
    double f = double(k) * df;
    if (f < n_lo) continue;
    double gd = gd_n0 * (n0 / f) * (n0 / f);
    // One-sided PSD Gd: amplitude of the cosine sqrt(2 Gd df); numpy-style unnormalised
    // inverse FFT gives x[m] = (1/n) sum X[k] e^{...}, so |X[k]| = n/2 * amplitude.
    double amp = std::sqrt(2.0 * gd * df) * double(n) / 2.0;
    double phase = 2.0 * kPi * uniform01(rng);
    spec[k] = std::polar(amp, phase);
  }
  spec.back() = 0;
  Eigen::FFT<double> fft;
  std::vector<double> out;
  fft.inv(out, spec, n);
  out.resize(count);
  return out;
}

std::complex<double> QuarterCar::body_accel_response(double f) const {
  // Laplace-domain transfer function Zs/Zr of the two-mass model, times s^2.
  std::complex<double> s(0.0, 2.0 * kPi * f);
  std::complex<double> susp = ks + cs * s;  // suspension force per unit relative displacement
  std::complex<double> body = s * s + susp;  // zs (s^2 + susp) = susp zu
  std::complex<double> wheel = mu * s * s + susp + kt;  // zu (mu s^2 + susp + kt) = susp zs + kt zr
  // zs = susp zu / body;  zu (wheel - susp^2 / body) = kt zr
  std::complex<double> zu_per_zr = kt / (wheel - susp * susp / body);
  std::complex<double> zs_per_zr = susp * zu_per_zr / body;
  return s * s * zs_per_zr;
}

std::vector<double> quarter_car_forward(const QuarterCar& c, std::span<const double> road, double dt,
                                        std::vector<double>* body_height) {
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

std::vector<double> quarter_car_inverse(const QuarterCar& car, std::span<const double> accel, double fs,
                                        double f_lo) {
  if (accel.empty()) return {};
  size_t n = next_pow2(accel.size() * 2);  // zero padding against wrap-around
  std::vector<double> padded(n, 0.0);
  double mean = 0;
  for (double a : accel) mean += a;
  mean /= double(accel.size());
  for (size_t i = 0; i < accel.size(); ++i) padded[i] = accel[i] - mean;
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spec;
  fft.fwd(spec, padded);
  double df = fs / double(n);
  for (size_t k = 0; k < spec.size(); ++k) {
    double f = double(k) * df;
    if (f < f_lo) {
      spec[k] = 0;
      continue;
    }
    spec[k] /= car.body_accel_response(f);
  }
  std::vector<double> out;
  fft.inv(out, spec, n);
  out.resize(accel.size());
  return out;
}

std::vector<double> displacement_from_speed(std::span<const double> gps_t, std::span<const float> gps_v,
                                            std::span<const double> t, int smooth) {
  if (gps_t.size() != gps_v.size() || gps_t.empty()) throw std::invalid_argument("speed: empty or mismatched");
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
    while (j + 1 < gps_t.size() && std::fabs(gps_t[j + 1] - t[i]) <= std::fabs(gps_t[j] - t[i])) ++j;
    double vi = v[j];
    if (i > 0) x[i] = x[i - 1] + 0.5 * (vi + prev_v) * (t[i] - t[i - 1]);
    prev_v = vi;
  }
  return x;
}

}  // namespace vkt::fusion
