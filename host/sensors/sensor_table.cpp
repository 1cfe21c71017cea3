// SPDX-License-Identifier: Apache-2.0
#include "host/sensors/sensor_table.h"

#include <algorithm>

#include "host/sensors/hdl64e_s2_elevations.h"

namespace vkt::sensors {
namespace {

// n beams spaced evenly from `low` to `high` degrees, lowest first.
std::vector<float> uniform_beams(int n, float low, float high) {
  std::vector<float> e(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) e[size_t(i)] = low + (high - low) * float(i) / float(n - 1);
  return e;
}

std::vector<float> hdl64e_beams() {
  return {std::begin(kHdl64eS2ElevationsDeg), std::end(kHdl64eS2ElevationsDeg)};
}

// VLP-16 user manual, Table 9-1: laser ids 0..15 alternate -15, +1, -13, +3, ... +15.
std::vector<float> vlp16_beams() {
  std::vector<float> e(16);
  for (int id = 0; id < 16; ++id) e[size_t(id)] = id % 2 == 0 ? float(-15 + id) : float(id);
  return e;
}

// VLP-32C user manual (63-9325), Table 9-6: elevation of laser ids 0..31.
std::vector<float> vlp32c_beams() {
  return {-25.0f,  -1.0f,  -1.667f, -15.639f, -11.31f, 0.0f,   -0.667f, -8.843f,
          -7.254f, 0.333f, -0.333f, -6.148f,  -5.333f, 1.333f, 0.667f,  -4.0f,
          -4.667f, 1.667f, 1.0f,    -3.667f,  -3.333f, 3.333f, 2.333f,  -2.667f,
          -3.0f,   7.0f,   4.667f,  -2.333f,  -2.0f,   15.0f,  10.333f, -1.333f};
}

// HDL-32E user's manual, "Laser Firing Sequence": DSR 0..31 from -30.67 to +10.67 in 1.33
// degree steps, interleaved (-30.67, -9.33, -29.33, -8.00, ...).
std::vector<float> hdl32e_beams() {
  std::vector<float> e(32);
  for (int id = 0; id < 32; ++id) {
    int step = id % 2 == 0 ? id / 2 : 16 + id / 2;  // lower bank, then upper bank
    e[size_t(id)] = -30.67f + 1.3333f * float(step);
  }
  return e;
}

std::vector<SensorSpec> make_table() {
  std::vector<SensorSpec> t;
  const float nf = kNotFound;
  // Fields: name, title, beams, simulator's azimuth steps, azimuth resolution, min and max range,
  // range noise, calibrated unit. HDL-64E: the beams of one real S2.1 calibration; the S3 is given
  // the same layout (README: we hold no S3 calibration).
  t.push_back({"hdl64e-s2", "Velodyne HDL-64E S2", hdl64e_beams(), 2048, nf, nf, nf, nf, true});
  t.push_back({"hdl64e-s3", "Velodyne HDL-64E S3", hdl64e_beams(), 2048, nf, nf, nf, nf, true});
  // HDL-32E user's manual: "valid data range 5 cm to 100 m".
  t.push_back({"hdl32e", "Velodyne HDL-32E", hdl32e_beams(), 2048, nf, 0.05f, 100.0f, nf, false});
  // VLP-16 user manual 8.1: all 16 lasers fire every 55.296 us, so 1808 firings a turn at 10 Hz.
  t.push_back({"vlp16", "Velodyne VLP-16", vlp16_beams(), 1808, 360.0f / 1808, nf, nf, nf, false});
  t.push_back({"vlp32c", "Velodyne VLP-32C", vlp32c_beams(), 1808, nf, nf, nf, nf, false});
  // Ouster OS1 (Gen 1 data sheet): 0.8-120 m (80 % target), repeatability +-1.5 cm at SNR > 250,
  // +-3 cm at SNR 100; vertical field +-16.6 deg (64 beams) or +-22.5 deg (128); 2048 columns.
  t.push_back({"os1-64", "Ouster OS1-64", uniform_beams(64, -16.6f, 16.6f), 2048, 360.0f / 2048,
               0.8f, 120.0f, 0.03f, false});
  t.push_back({"os1-128", "Ouster OS1-128", uniform_beams(128, -22.5f, 22.5f), 2048, 360.0f / 2048,
               0.8f, 120.0f, 0.03f, false});
  return t;
}

}  // namespace

float SensorSpec::elevation_min_deg() const {
  return *std::min_element(elevations_deg.begin(), elevations_deg.end());
}

float SensorSpec::elevation_max_deg() const {
  return *std::max_element(elevations_deg.begin(), elevations_deg.end());
}

const std::vector<SensorSpec>& sensor_table() {
  static const std::vector<SensorSpec> table = make_table();
  return table;
}

const SensorSpec* find_sensor(std::string_view name) {
  for (const SensorSpec& s : sensor_table())
    if (s.name == name) return &s;
  return nullptr;
}

std::string sensor_names() {
  std::string names;
  for (const SensorSpec& s : sensor_table()) names += (names.empty() ? "" : ", ") + s.name;
  return names;
}

}  // namespace vkt::sensors
