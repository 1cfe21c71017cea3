// SPDX-License-Identifier: Apache-2.0
// The spinning lidars pipeline A knows (issue 28 item 1): beam elevations, azimuth resolution,
// range and range noise of each, from the makers' public data sheets and manuals (sources and
// the figures we could not find: host/sensors/README.md). A figure no source gave is NaN
// (kNotFound), never a guess; the simulator says what it uses in its place (host/sim/README.md).
//
//   const sensors::SensorSpec* s = sensors::find_sensor("vlp16");
//   s->elevations_deg.size();  // 16 beams
#pragma once
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace vkt::sensors {

inline constexpr float kNotFound = std::numeric_limits<float>::quiet_NaN();

struct SensorSpec {
  std::string name;   // the CLI's name: "hdl64e-s2", "vlp16", "os1-64", ...
  std::string title;  // "Velodyne HDL-64E S2"
  // Beam elevations in degrees (positive up), in the sensor's ring order (laser id or row).
  std::vector<float> elevations_deg;
  // Shots per beam and turn the simulator fires (360 / the azimuth resolution at 10 Hz where a
  // source gives it; README says where it does not).
  int azimuth_steps = 0;
  float azimuth_resolution_deg = kNotFound;  // at 10 Hz, from a source
  float min_range_m = kNotFound, max_range_m = kNotFound;
  float range_noise_m = kNotFound;  // one sigma (or the data sheet's "accuracy")
  // The beam table is a per-unit calibration (true) or the data sheet's design values.
  bool calibrated_unit = false;

  float elevation_min_deg() const;
  float elevation_max_deg() const;
  int beams() const { return int(elevations_deg.size()); }
};

// Every sensor, HDL-64E S2 first (the simulator's and the built-in models' sensor).
const std::vector<SensorSpec>& sensor_table();
// nullptr for a name the table does not hold (names are matched exactly, lower case).
const SensorSpec* find_sensor(std::string_view name);
// "hdl64e-s2, hdl64e-s3, ..." for help texts and errors.
std::string sensor_names();

}  // namespace vkt::sensors
