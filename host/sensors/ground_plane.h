// SPDX-License-Identifier: Apache-2.0
// The ground plane under the sensor, found from the scan (issue 28 item 2): the sensor's height
// above it and the sensor's roll and pitch against it, per scan, on the CPU (this function is the
// only implementation: a few ms a scan, perf/results/sensors.md).
//
// Robust against curbs, slopes, walls, cars and vegetation by construction:
//   1. the scan around the sensor (2-12 m) is cut into polar bins (36 sectors x 1.5 m rings), and
//      each bin keeps its lowest point only: walls, cars, trunks and grass put their points
//      above the ground, so the lowest point of a bin is ground wherever the bin sees ground;
//   2. a plane z = a x + b y + c is fitted to those points by iteratively reweighted least
//      squares with Tukey's biweight (c = 4.685 robust sigmas, sigma from the median absolute
//      residual, at least 3 cm; 4 iterations at a 10 cm floor first, so that a curb's top or a
//      ditch's bottom cannot capture the start), nearer rings weighted more (1 / (1 + ring / 2)),
//      from the level plane at the median height of the nearest rings (2-5 m: what the vehicle
//      stands on);
//   3. the lowest point of a bin lies below the ground by its noise, so the plane is refitted
//      (twice, biweight within 8 cm) to every point within 8 m near it.
//   Bins on a sidewalk behind a curb, in a ditch or on a slope away from the road lie off the
//   dominant plane and get weight 0.
// Conventions: the sensor frame of host/io (x forward, y left, z up); height_m is the distance
// from the sensor's origin to the plane; pitch_deg > 0 when the sensor's nose points down, roll_deg
// > 0 when its left side is up (the simulator's vehicle attitude, host/sim/scan_sim.h), both
// the rotation that takes the plane's normal to the sensor's z axis.
#pragma once
#include <cstddef>
#include <span>

#include "host/io/point_cloud.h"

namespace vkt::sensors {

struct GroundPlaneOptions {
  float min_range_m = 2.0f, max_range_m = 12.0f;  // horizontal range of the bins
  int sectors = 36;
  float ring_m = 1.5f;
  // Every stride-th point of the scan feeds the bins and the refit (deterministic: points 0,
  // stride, 2 stride, ...). 1: every point. The default 2 halves the cost; on the 24 real
  // HDL-64E scans the plane stays within 1 cm and 0.1 deg of stride 1's (tests/sensors
  // ground_plane_test.cpp, GroundPlane.SubsampledPlaneMatchesFullOnRealScans).
  int stride = 2;
};

struct GroundPlane {
  bool found = false;  // false: under 10 bins hold ground (the values are then NaN)
  double height_m = 0, roll_deg = 0, pitch_deg = 0;
  size_t bins = 0;        // bins with a point
  size_t support = 0;     // of them, those the fit kept (weight > 0)
  double residual_m = 0;  // robust sigma of the kept bins' residuals
};

GroundPlane estimate_ground_plane(std::span<const io::Point> points,
                                  const GroundPlaneOptions& options = {});

}  // namespace vkt::sensors
