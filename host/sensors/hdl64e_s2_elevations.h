// SPDX-License-Identifier: Apache-2.0
// The 64 laser elevations (degrees, positive = up) of a real Velodyne HDL-64E S2.1, laser 0..63.
// Source (copied from the project's shared data file hdl64e_s2_elevations.csv, whose header says):
//   Velodyne HDL-64E S2.1: vertical angle of each of the 64 lasers, in degrees (positive = up).
//   Converted from the per-laser vert_correction (radians) of the public calibration file
//   velodyne_pointcloud/params/64e_s2.1-sztaki.yaml in the ros-drivers/velodyne repository (BSD
//   licence). Lasers 0-31 are the upper block, 32-63 the lower block; the two blocks fire in pairs
//   (0/32, 1/33, ...). Calibration is per unit: treat these as one realistic unit, not as the
//   model's specification.
#pragma once

namespace vkt::sensors {

inline constexpr float kHdl64eS2ElevationsDeg[64] = {
    -8.77f,  -8.36f,  2.49f,   2.98f,   -7.78f,  -7.26f,  -10.86f, -10.36f, -6.86f,  -6.26f,
    -9.82f,  -9.34f,  -2.59f,  -2.06f,  -5.67f,  -5.19f,  -1.59f,  -1.15f,  -4.70f,  -4.17f,
    -0.57f,  -0.22f,  -3.71f,  -3.19f,  3.50f,   4.00f,   0.51f,   0.98f,   4.49f,   4.97f,
    1.45f,   1.97f,   -22.73f, -22.36f, -11.52f, -10.95f, -21.89f, -21.31f, -24.85f, -24.42f,
    -20.86f, -20.12f, -23.85f, -23.18f, -16.55f, -16.11f, -19.57f, -19.18f, -15.69f, -15.18f,
    -18.72f, -18.22f, -14.60f, -14.08f, -17.76f, -17.11f, -10.54f, -9.99f,  -13.41f, -12.97f,
    -9.62f,  -9.07f,  -12.42f, -12.07f,
};

}  // namespace vkt::sensors
