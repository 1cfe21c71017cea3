// SPDX-License-Identifier: Apache-2.0
// ISO 8608 road profiles: displacement PSD Gd(n) = Gd(n0) (n / n0)^-w, n0 = 0.1 cycles/m,
// waviness w = 2, classes A-H by Gd(n0) (geometric means 16e-6 .. 262144e-6 m^3, a factor 4 per
// class), plus a short-wavelength texture term per surface, Gt(n) = Gt(nt) (n / nt)^-wt.
// synthesize_road draws a seeded profile whose one-sided PSD is Gd + Gt: a sum of cosines at
// the FFT frequencies k / (N dx) with amplitudes sqrt(2 G(n_k) dn) and uniform random phases
// (deterministic amplitudes: when the road has a power-of-two number of samples its periodogram
// equals the model bin for bin; otherwise the longer synthesis is truncated).
// Below n_min (default 0.01 cycles/m, about ISO's lowest band) the PSD is held at Gd(n_min).
// The surface presets' texture levels are illustrative, not measured (documented in README.md).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vkt::spectral {

struct RoadSpec {
  double gd_n0 = 64e-6;  // Gd(n0), m^2 / (cycles/m); class B
  double n0 = 0.1;       // cycles/m
  double waviness = 2.0;
  double n_min = 0.01;    // cycles/m
  double texture_gd = 0;  // Gt(nt), m^2 / (cycles/m); 0: none
  double texture_n = 10;  // nt, cycles/m
  double texture_waviness = 1.0;
  double n_max = 0;  // cycles/m; above it the PSD is 0 (band-limited roads); 0: up to Nyquist
};

// 'A'..'H' (either case); throws std::invalid_argument otherwise.
RoadSpec iso8608_class(char road_class);
// "asphalt", "concrete", "grass", "gravel" (pipeline B's terrains), or "A".."H".
RoadSpec road_preset(const std::string& name);

double road_psd(const RoadSpec& spec, double n);  // one-sided, m^2 / (cycles/m)

// Heights (m) at x = j dx, j < round(length_m / dx); the same seed gives the same road.
std::vector<double> synthesize_road(const RoadSpec& spec, double length_m, double dx,
                                    uint64_t seed);

}  // namespace vkt::spectral
