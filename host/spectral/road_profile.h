// SPDX-License-Identifier: Apache-2.0
// Road profile y(x) from an accelerometer and a speed sensor (seed 001 Sec. 2.1.1-2.1.4):
//   1. acceleration (rate_hz) -> road height y(t) by the inverse quarter car (quarter_car.h);
//   2. speed (speed_rate_hz, 10 Hz GPS in 001) low-pass filtered (2nd-order Butterworth run
//      forward and backward: zero phase, edges padded with the end values);
//   3. the filtered speed taken nearest-neighbour at the accelerometer instants and integrated,
//      x(t) = integral of |v| dt (trapezoids). 001 interpolates x(t) itself nearest-neighbour;
//      that makes x a staircase and y(x) many-valued, so we take the speed nearest-neighbour and
//      integrate at the sensor rate instead (the same x at the 10 Hz instants, continuous between);
//   4. y(x) interpolated onto a uniform grid by cubic Hermite (Catmull-Rom slopes; stops, where x
//      does not advance, keep the last height) and cut into segments of segment_m metres (4 m, the
//      vehicle's length in 001) of samples_per_segment samples each (dx = segment_m /
//      samples_per_segment); a partial last segment is dropped.
#pragma once
#include <span>
#include <vector>

#include "host/spectral/quarter_car.h"

namespace vkt::spectral {

struct RoadProfileOptions {
  QuarterCar car;
  double highpass_hz = 0.5;      // inverse quarter car
  double speed_cutoff_hz = 1.0;  // speed low-pass
  double segment_m = 4.0;
  size_t samples_per_segment = 1024;  // dx = 3.9 mm: up to 128 cycles/m
};

struct RoadSegments {
  std::vector<float> heights;  // count x samples, metres
  size_t count = 0, samples = 0;
  double dx = 0;        // metres between samples
  double distance = 0;  // metres driven
};

// Zero-phase 2nd-order Butterworth low-pass.
std::vector<double> lowpass_zero_phase(std::span<const double> v, double rate_hz, double cutoff_hz);
// x at each of `samples` instants j / rate_hz from speed samples at speed_rate_hz (step 3).
std::vector<double> displacement(std::span<const double> speed, double speed_rate_hz,
                                 size_t samples, double rate_hz);
// y at x0 + j dx for j < count, from samples (x non-decreasing, y); step 4.
std::vector<double> resample_uniform(std::span<const double> x, std::span<const double> y,
                                     double x0, double dx, size_t count);
// Steps 1-4. Throws std::invalid_argument naming the fault (empty, non-finite, a speed record
// shorter than the acceleration's, a drive shorter than one segment...).
RoadSegments road_profile_segments(std::span<const double> accel, double rate_hz,
                                   std::span<const double> speed, double speed_rate_hz,
                                   const RoadProfileOptions& options = {});

}  // namespace vkt::spectral
