// SPDX-License-Identifier: Apache-2.0
// A multi-sensor drive as pipeline B reads it (seed 001 Sec. 2): the sensors of 001's CRUISE
// vehicle, time-stamped, with ground truth per road position. host/sim's drive simulator makes
// one (its header describes the road, the vehicle and each sensor); `read_drive` reads one from
// disk (format: host/fusion/README.md, "Drive directory").
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace vkt::fusion {

enum Terrain : int32_t { kAsphalt = 0, kConcrete = 1, kGrass = 2, kGravel = 3, kTerrainCount = 4 };
const char* terrain_name(int terrain);  // "asphalt", ...

constexpr double kPatchLength = 4.0;  // m, 001 Sec. 2.1.4 (the vehicle's length)

// One stretch of road: [start_m, end_m) of path length, one terrain.
struct Stretch {
  double start_m = 0, end_m = 0;
  int32_t terrain = 0;
  double gd_n0 = 0;        // ISO 8608 Gd(n0), m^3
  double texture_rms = 0;  // m
  double target_kmh = 0;
  double stop_at_m = -1;  // < 0: no stop
};
int32_t terrain_at(const std::vector<Stretch>& stretches, double s);  // -1 outside

// A laser scanner: beam j at angle first_deg + j step_deg in its scan plane.
struct LrfGeometry {
  int beams = 0;
  double first_deg = 0, step_deg = 0.5;
  double height_m = 0;     // above the road
  double tilt_deg = 0;     // scan plane tilt below the horizontal (90 = straight down)
  double footprint_m = 0;  // longitudinal offset of the scan line from the reference point
  double roi_m = 1.3;      // width of the region of interest (001 Sec. 2.3.2)
};

// The sensors' rates, mounts and geometry: what a sensor's per-patch feature stage needs besides
// the patch's data (sensors.h, PatchClassifier).
struct SensorRig {
  double accel_hz = 1000, gps_hz = 10;
  double accel_lateral_m = 0.7;
  double camera_footprint_m = -0.6, camera_pixel_m = 0.01;
  int camera_width = 64, camera_height = 64;
  LrfGeometry down_geo, fwd_geo;  // lrf_down, lrf_fwd
};

struct DriveLog : SensorRig {
  uint64_t seed = 0;
  double duration_s = 0;
  std::vector<Stretch> stretches;

  std::vector<double> accel_t;
  std::vector<float> accel;  // m/s^2
  std::vector<double> gps_t;
  std::vector<float> gps_speed;  // m/s
  std::vector<float> gps_xy;     // N x 2, m
  std::vector<double> lrf_down_t;
  std::vector<float> lrf_down;  // N x beams, m
  std::vector<double> lrf_fwd_t;
  std::vector<float> lrf_fwd;  // N x beams, m
  std::vector<double> camera_t;
  std::vector<uint8_t> camera;  // N x H x W
  // Ground truth at 100 Hz: path position of the reference point and the terrain under it.
  std::vector<double> truth_t, truth_s;
  std::vector<int32_t> truth_terrain;
  nlohmann::json nuisances =
      nlohmann::json::object();  // the simulator's nuisance settings (host/sim)

  nlohmann::json manifest() const;
};

// DIR/manifest.json and the .npy files it lists (+ camera/NNNNNN.png, truth.png).
void write_drive(const DriveLog& log, const std::string& dir, bool write_png = true);
// Reads and checks a drive directory: every file present, dtypes and shapes consistent with
// the manifest and each other, times finite and increasing, values finite. Throws
// std::runtime_error("<file>: <what is wrong>").
DriveLog read_drive(const std::string& dir);

}  // namespace vkt::fusion
