// SPDX-License-Identifier: Apache-2.0
#include "host/spectral/iso8608.h"

#include <bit>
#include <cctype>
#include <cmath>
#include <complex>
#include <numbers>
#include <stdexcept>
#include <unsupported/Eigen/FFT>

#include "host/common/random.h"

namespace vkt::spectral {

RoadSpec iso8608_class(char road_class) {
  int c = std::toupper(static_cast<unsigned char>(road_class)) - 'A';
  if (c < 0 || c > 7)
    throw std::invalid_argument(std::string("unknown ISO 8608 class '") + road_class + "' (A-H)");
  RoadSpec s;
  s.gd_n0 = 16e-6 * std::pow(4.0, c);
  return s;
}

RoadSpec road_preset(const std::string& name) {
  if (name.size() == 1) return iso8608_class(name[0]);
  RoadSpec s;
  if (name == "asphalt") {
    s = iso8608_class('A');
    s.texture_gd = 5e-9, s.texture_waviness = 1.0;
  } else if (name == "concrete") {
    s = iso8608_class('A');
    s.texture_gd = 2e-9, s.texture_waviness = 0.5;
  } else if (name == "grass") {
    s = iso8608_class('C');
    s.texture_gd = 5e-8, s.texture_waviness = 1.5;
  } else if (name == "gravel") {
    s = iso8608_class('C');
    s.texture_gd = 2e-7, s.texture_waviness = 0.8;
  } else {
    throw std::invalid_argument("unknown road '" + name +
                                "' (asphalt, concrete, grass, gravel or A-H)");
  }
  return s;
}

double road_psd(const RoadSpec& s, double n) {
  if (!(n > 0) || (s.n_max > 0 && n > s.n_max)) return 0.0;
  double g = s.gd_n0 * std::pow(std::max(n, s.n_min) / s.n0, -s.waviness);
  if (s.texture_gd > 0) g += s.texture_gd * std::pow(n / s.texture_n, -s.texture_waviness);
  return g;
}

std::vector<double> synthesize_road(const RoadSpec& spec, double length_m, double dx,
                                    uint64_t seed) {
  if (!(dx > 0) || !std::isfinite(dx))
    throw std::invalid_argument("road: dx must be a positive number");
  if (!(length_m >= 2 * dx) || !std::isfinite(length_m))
    throw std::invalid_argument("road: length must cover two samples");
  if (length_m / dx > 1e8) throw std::invalid_argument("road: more than 1e8 samples");
  const size_t samples = size_t(std::llround(length_m / dx));
  const size_t n = std::bit_ceil(samples);  // a power of two: fast FFT; the tail is dropped
  const double dn = 1.0 / (double(n) * dx);
  Random<SplitMix64> rng(seed);  // portable: std distributions differ between libraries
  std::vector<std::complex<double>> c(n, 0.0);
  for (size_t k = 1; k < n / 2; ++k) {
    double amp = std::sqrt(2.0 * road_psd(spec, double(k) * dn) * dn);
    double phase = 2.0 * std::numbers::pi * rng.uniform();
    c[k] = 0.5 * amp * std::polar(1.0, phase);
    c[n - k] = std::conj(c[k]);
  }
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> z;
  fft.inv(z, c);  // divides by n
  std::vector<double> out(samples);
  for (size_t j = 0; j < samples; ++j) out[j] = z[j].real() * double(n);
  return out;
}

}  // namespace vkt::spectral
