// SPDX-License-Identifier: Apache-2.0
// Laser line striper image simulator (seed 002, Sec. 2.1 and 3.1): 640 x 480 grey infrared
// images of a laser line on asphalt, grass, gravel and sand, with the calibration (laser-plane
// homography) and the ground truth (class, true line row per column).
//
// Geometry (world frame: X forward, Y left, Z up, metres, ground plane Z = 0):
//   laser at (0, 0, 0.37), its plane holds the Y axis and points 25 degrees below horizontal;
//   camera at (camera_forward_m, 0, 0.53), looking forward 48 degrees below horizontal.
// 002 gives no horizontal offset between laser and camera; we put the camera where its optical
// axis meets the laser line on flat ground (0.316 m ahead of the laser), so the flat-ground
// line runs across the image centre. The focal length makes the line span `patch_width_m`
// (0.45 m) across the 640 columns: 0.70 mm per pixel along the line (002: "< 1 mm, ~0.8 mm").
//
// Laser-plane coordinates (x, y), the convention of the whole striper pipeline:
//   x = lateral position along the line (world Y, metres, positive to the left),
//   y = height above the nominal ground plane (world Z, metres).
// Both are affine coordinates on the laser plane, so image -> plane is exactly a homography:
//   [x, y, w]^T = H [u, v, 1]^T, (x, y) = (x/w, y/w), u = column, v = row, pixel centres at
//   integer coordinates.
//
// Image model: grey = laser band * albedo + ambient(lux) * albedo + noise, clipped to [0, 255].
// The band is a Gaussian across the line (per-terrain width) plus a wide halo of scattered laser
// light that lights the surface texture near the line; the IR filter and pulsed laser of the
// CMU striper suppress ambient light, so ambient is a small term (it scales with lux).
#pragma once
#include <glm/glm.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/io/image.h"
#include "host/striper/calibration.h"

namespace vkt::sim {

// Class ids of pipeline C (ARCHITECTURE "Conventions").
enum class StriperTerrain : int32_t { Asphalt = 0, Grass = 1, Gravel = 2, Sand = 3 };
constexpr int kStriperTerrains = 4;
const char* striper_terrain_name(StriperTerrain t);  // "asphalt", "grass", "gravel", "sand"

struct StriperGeometry {
  double laser_height_m = 0.37, laser_pitch_deg = 25.0;
  double camera_height_m = 0.53, camera_pitch_deg = 48.0;
  int width = 640, height = 480;
  double patch_width_m = 0.45;  // line length seen across the image on flat ground

  glm::dvec3 camera_position() const;  // world frame
  double focal_px() const;             // fx = fy
  // World point -> image (u, v); z of the result is the depth along the optical axis.
  glm::dvec3 project(const glm::dvec3& world) const;
  // Laser-plane (x, y) -> world point.
  glm::dvec3 plane_to_world(double x, double y) const;
  // Image (u, v, 1) -> laser plane (x, y, w): the calibration, H[row][col], H[2][2] = 1.
  glm::dmat3 homography() const;
};

struct StriperImageSpec {
  StriperTerrain terrain = StriperTerrain::Asphalt;
  bool red_sand = false;  // sand of another colour (darker in the infrared), 002 Sec. 3.3.7
  bool indoor = false;    // the small, more homogeneous indoor patches of 002 Fig. 10
  double lux = 653.0;     // ambient light
  uint64_t seed = 1;
  bool laser_off = false;  // no line at all (a bad-input case for the pipeline)
};

struct StriperImage {
  io::GrayImage image;
  std::vector<float> line_row;  // true row of the line centre per column; NaN: no line visible
  std::vector<float> height_m;  // true terrain height under the line per column (NaN: none)
};

StriperImage render_striper_image(const StriperGeometry& geometry, const StriperImageSpec& spec);

// The calibration file written beside the images (JSON): homography and the geometry.
void write_striper_calibration(const std::string& path, const StriperGeometry& geometry);
// The calibration of a geometry, as striper::read_calibration would read the calibration.json
// that write_striper_calibration writes for it (no file round trip).
striper::Calibration calibration_of(const StriperGeometry& geometry);

struct StriperDatasetOptions {
  uint64_t seed = 1;
  int samples = 100;          // per terrain in each of train, test, validation (002: 500)
  int indoor_samples = -1;    // per terrain and lighting level; -1: samples / 2 (at least 1)
  int red_sand_samples = -1;  // -1: samples / 2 (at least 1)
  int threads = 2;
};

// Writes the data set under `out` (created if missing) and returns the manifest it wrote to
// out/manifest.json. Layout and formats: host/striper/README.md.
// `progress(done, total)` is called after each image when set.
std::string simulate_striper_dataset(const std::string& out, const StriperDatasetOptions& options,
                                     const std::function<void(size_t, size_t)>& progress = {});

// The four indoor lighting conditions of 002 Sec. 3.2 (lux); the first is used for training.
inline constexpr double kIndoorLux[4] = {653.0, 338.0, 293.0, 0.24};

}  // namespace vkt::sim
