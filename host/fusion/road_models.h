// SPDX-License-Identifier: Apache-2.0
// Road and vehicle models the drive simulator and the accelerometer stage need: ISO 8608 road
// profiles, the quarter-car model (forward and inverse) and speed-to-displacement integration.
//
// The ISO 8608 synthesis and the quarter car's inverse are host/spectral's (issue 5); these are
// thin adapters. Kept here: the forward model with the body displacement as a second output
// (the simulator lifts the laser scanners with the body; host/spectral's returns acceleration
// only) and the displacement from time-stamped GPS speeds (host/spectral's takes a fixed rate).
//
// ISO 8608: displacement PSD Gd(n) = Gd(n0) (n / n0)^-w, n0 = 0.1 cycles/m, waviness w = 2;
// classes A..H have Gd(n0) = 16e-6 * 4^k m^3 (k = 0..7, the geometric means of the classes).
// Quarter car (per unit sprung mass, the 'golden car' by default):
//   zs'' = ks (zu - zs) + cs (zu' - zs')
//   mu zu'' = -ks (zu - zs) - cs (zu' - zs') + kt (zr - zu)
// with zr the road height under the tyre, zs the body, zu the wheel. The accelerometer reads
// zs'' (on the sprung side of the suspension).
#pragma once
#include <complex>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace vkt::fusion {

// Gd(n0) of an ISO 8608 class letter index (0 = A ... 7 = H), m^3.
double iso8608_gd(int class_index);

// A uniformly sampled road profile of `count` samples dx apart with PSD Gd(n0) (n/n0)^-2 between
// n_lo and the Nyquist frequency (random phases, one inverse FFT), zero mean.
std::vector<double> iso8608_profile(size_t count, double dx, double gd_n0, double n_lo,
                                    std::mt19937_64& rng);

struct QuarterCar {
  double ks = 63.3, kt = 653.0, cs = 6.0, mu = 0.15;  // per unit sprung mass: 1/s^2, 1/s^2, 1/s, -
  // Body acceleration over frequency f (Hz) per unit road displacement: H(f) = A_s / Z_r.
  std::complex<double> body_accel_response(double f) const;
};

// Forward: road heights under the tyre at steps of dt (s) -> body accelerations (m/s^2) at the
// same steps (RK4, the road linearly interpolated within a step).
// With body_height, also the body displacement zs at each step (m).
std::vector<double> quarter_car_forward(const QuarterCar& car, std::span<const double> road,
                                        double dt, std::vector<double>* body_height = nullptr);

// Inverse (001 Sec. 2.1.1): body accelerations at rate fs -> road heights, by dividing the
// spectrum by H(f) (one FFT of the whole record, zero padded to a power of two), below
// f_lo Hz set to zero (the double integration has no information there).
std::vector<double> quarter_car_inverse(const QuarterCar& car, std::span<const double> accel,
                                        double fs, double f_lo = 0.5);

// Zero-phase low-pass in place: a 4th-order Butterworth (two biquads) at f_c Hz, run forward
// then backward (8th-order magnitude, -6 dB at f_c, no delay). Throws on f_c outside (0, fs/2).
void lowpass_zero_phase(std::vector<double>& y, double fs, double f_c);

// 001 Sec. 2.1.2: GPS speed (rate gps_hz) low-pass filtered (centred moving average over
// `smooth` samples), nearest-neighbour interpolated to times `t`, |v| integrated (trapezoid).
std::vector<double> displacement_from_speed(std::span<const double> gps_t,
                                            std::span<const float> gps_v, std::span<const double> t,
                                            int smooth = 5);

}  // namespace vkt::fusion
