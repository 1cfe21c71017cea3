// SPDX-License-Identifier: Apache-2.0
// Quarter-car model (seed 001 Sec. 2.1.1): road height under the wheel <-> body (sprung-mass)
// acceleration. Parameters per unit sprung mass; the default is the 'golden car'
// (ks/ms 63.3 1/s^2, kt/ms 653 1/s^2, cs/ms 6 1/s, mu/ms 0.15).
//   zs'' = -ks (zs - zu) - cs (zs' - zu')
//   mu zu'' = ks (zs - zu) + cs (zs' - zu') + kt (zr - zu)
// Body acceleration per road height, s = 2 pi i f, B = cs s + ks:
//   H(s) = kt B s^2 / ((s^2 + B)(mu s^2 + kt) + B s^2)
// forward: RK4 in time (several substeps per sample, the road linearly interpolated between
// samples), starting at rest on the first road height.
// inverse: deconvolution in frequency, Zr(f) = A(f) / H(f), over the whole record zero-padded
// to at least twice its length (so the inverse is not circular); H has a double zero at f = 0,
// so frequencies below highpass_hz are set to zero (the road's slow undulation cannot be
// recovered from an accelerometer). 001 refers to [9] for the procedure; this is our reading.
#pragma once
#include <array>
#include <complex>
#include <span>
#include <vector>

namespace vkt::spectral {

struct QuarterCar {
  double ks = 63.3;       // suspension stiffness / ms, 1/s^2
  double kt = 653;        // tyre stiffness / ms, 1/s^2
  double cs = 6;          // damping / ms, 1/s
  double mu = 0.15;       // unsprung / sprung mass
  void validate() const;  // throws std::invalid_argument unless all are positive and finite
};

std::complex<double> body_acceleration_response(const QuarterCar& car, double f_hz);
// Suspension stroke per road height, (zs - zu) / zr = -kt s^2 / ((s^2 + B)(mu s^2 + kt) + B s^2):
// the quantity the IRI rectifies (iri.h).
std::complex<double> suspension_stroke_response(const QuarterCar& car, double f_hz);

// The model as x' = A x + b zr, x = (zs, zs', zu, zu'), row-major A (4 x 4) and b (4).
struct QuarterCarStateSpace {
  double a[16], b[4];
};
QuarterCarStateSpace quarter_car_state_space(const QuarterCar& car);

// The forward model's states (zs, zs', zu, zu') at each road sample, by the same RK4 as
// quarter_car_forward, from the given start state.
std::vector<std::array<double, 4>> quarter_car_states(const QuarterCar& car,
                                                      std::span<const double> road, double rate_hz,
                                                      std::array<double, 4> start,
                                                      int substeps = 8);

// Road heights (m) sampled at rate_hz -> body acceleration (m/s^2) at the same instants.
std::vector<double> quarter_car_forward(const QuarterCar& car, std::span<const double> road,
                                        double rate_hz, int substeps = 8);
// Body acceleration (m/s^2) at rate_hz -> road height (m) under the wheel, y(t).
std::vector<double> quarter_car_inverse(const QuarterCar& car, std::span<const double> accel,
                                        double rate_hz, double highpass_hz = 0.5);

}  // namespace vkt::spectral
