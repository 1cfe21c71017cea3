// SPDX-License-Identifier: Apache-2.0
// The drive simulator's vehicle and sensors (host/sim/drive_sim.h describes each), one function
// per sensor. Each sensor draws from its own random stream (drive_random.h), so the functions
// are independent of each other and of their order.
#pragma once
#include <cstdint>
#include <vector>

#include "host/fusion/drive_log.h"
#include "host/sim/drive_road.h"

namespace vkt::sim::drive {

// The vehicle's motion at the accelerometer's rate (1 kHz): path position, speed and plane
// position of the reference point (rear axle), and the quarter car's body heave and body
// acceleration driven by the road under the left rear tyre.
struct Motion {
  double dt = 0;
  std::vector<double> s, v, x, y;  // m, m/s, m, m
  double s_end = 0;                // path position after the last step, m
  std::vector<double> body;        // sprung-mass displacement, m
  std::vector<double> body_accel;  // sprung-mass acceleration, m/s^2 (noise-free)
  size_t steps() const { return s.size(); }
  size_t step_at(double t) const;  // nearest step, clamped
};

// Speed profile (stretch targets, turns, stops, acceleration and braking limits) integrated at
// rate_hz for duration_s.
Motion drive_vehicle(const Road& road, uint64_t seed, double duration_s, double rate_hz);
// The quarter car under the tyre at lateral_m (5 cm tyre envelope): fills body, body_accel.
void drive_suspension(const Road& road, double lateral_m, Motion& motion);

fusion::LrfGeometry down_geometry();
fusion::LrfGeometry forward_geometry();

// Each fills its streams of `log` (times and samples) at the sensor's rate.
void simulate_accelerometer(const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                            fusion::DriveLog& log);
void simulate_gps(const Motion& m, uint64_t seed, fusion::DriveLog& log);
void simulate_lrf_down(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                       fusion::DriveLog& log);
void simulate_lrf_fwd(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                      fusion::DriveLog& log);
void simulate_camera(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                     fusion::DriveLog& log);
// Ground truth at 100 Hz: path position and the terrain under the reference point.
void record_truth(const Road& road, const Motion& m, fusion::DriveLog& log);

}  // namespace vkt::sim::drive
