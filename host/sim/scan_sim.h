// SPDX-License-Identifier: Apache-2.0
// Simulated Velodyne HDL-64E S2 scans with ground truth (pipeline A, 000 Sec. III).
//
// A procedural scene is built as a 2.5-D surface on a 0.1 m raster covering +-122 m around
// the vehicle (height and class per pixel; no overhangs), and each laser shot is ray cast
// through it (two-level DDA with 1.6 m max-height blocks), so obstacles shadow what is behind
// them. Scenes (all with the vehicle on a drivable surface at the origin, facing +x):
//   urban:  a street grid (10 m roads every 60 m, 3 m sidewalks behind 0.15 m curbs), building
//           walls 6-20 m high, parked cars, street poles, lawns with trees and low hedges.
//   rural:  a winding 6 m road with 0.6 m ditches, grass fields on rolling hills, rocks,
//           bushes, thin fence posts, scattered trees, a stone wall and a 2.5 m descent.
//   forest: a curving 3.5 m dirt track on steeper hills, dense trunks, bushes, rocks,
//           undergrowth up to 0.4 m.
//   test-wall: flat road and one 2.5 m high, 10 m wide wall 10 m ahead (checks the shadows).
// Pixel classes: road (paved or track surface), rough (everything else walkable: grass,
// undergrowth, curbs, ditches, slopes up to 45 deg), obstacle (any object part >= 0.25 m above
// its ground, and terrain steeper than 45 deg).
//
// Sensor: HDL-64E S2 with the 64 elevations of a real calibration
// (host/sensors/hdl64e_s2_elevations.h, +4.97 .. -24.85 deg), `azimuth_steps` shots per laser and
// turn (2048: ~131k shots, ~100-125k returns), returns between 2.5 m and max_range, Gaussian range
// noise (sigma range_noise_m), mounted sensor_height_m above the ground at the origin; the
// vehicle's pitch and roll are drawn from N(0, attitude_sigma_deg) clipped to 3 sigma. Points are
// given in the sensor frame (x forward, y left, z up, tilted with the vehicle), as the sensor
// reports them; intensity is a material reflectance in [0, 1] with noise.
//
// Truth: grid rows x cols (grid_spec.h orientation) in the gravity-aligned frame at the sensor:
// obstacle if a return binned into the cell hit an obstacle pixel, or if obstacle pixels cover
// at least half the cell; else road if at least half its pixels are road; else rough; and
// unknown (3) for every cell that received no return. Returns are binned with grid::cell_index
// on the sensor-frame points, exactly as the feature pass bins them. (An obstacle whose pixels
// touch a cell but that no return in the cell hit is invisible to any classifier there.)
// Deterministic: the same options give the same points and truth on every platform (own RNG).
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"

namespace vkt::sim {

using grid::GridSpec;

// The sensor (issue 28 item 5): any of host/sensors' table. Its beams are cast; the shots a turn,
// the range limits and the range noise are the table's unless set here, and where the table has
// no figure (a data sheet we could not find) the HDL-64E S2 simulator's own: 2.5 m minimum range,
// 120 m maximum (also the scene's edge), 2 cm noise. The default, the HDL-64E S2 2 m up, gives
// the same bytes as before the table existed.
struct ScanSimOptions {
  std::string scene = "rural";  // urban | rural | forest
  uint64_t seed = 1;
  GridSpec grid;
  std::string sensor = "hdl64e-s2";  // host/sensors/sensor_table.h name
  float sensor_height_m = 2.0f;
  std::optional<int> azimuth_steps;    // the sensor's when unset (HDL-64E S2: 2048)
  std::optional<float> min_range_m;    // the sensor's when unset (HDL-64E S2: 2.5 m)
  std::optional<float> max_range_m;    // the sensor's when unset, at most 120 m
  std::optional<float> range_noise_m;  // the sensor's when unset (HDL-64E S2: 0.02 m)
  float attitude_sigma_deg = 1.0f;
  float obstacle_density = 1.0f;  // multiplies the number of rocks, bushes, trees, poles, cars
};

// Why a cell's truth is what it is (diagnostics, SimulatedScan::truth_source): no return, road or
// rough ground, or the object whose obstacle pixel made the cell an obstacle (the tallest one a
// return hit, else the tallest in the cell); steep = terrain steeper than 45 deg.
enum TruthSource : uint8_t {
  kSourceNone,
  kSourceGround,
  kSourceRock,
  kSourceBush,
  kSourceWall,
  kSourceTree,
  kSourcePost,
  kSourceCar,
  kSourceSteep
};
std::vector<std::string> truth_source_names();  // indexed by TruthSource

struct SimulatedScan {
  io::PointCloud points;
  std::vector<uint8_t> truth;  // rows x cols, class ids (0 road, 1 rough, 2 obstacle, 3 unknown)
  int rows = 0, cols = 0;
  // Diagnostics per cell (rows x cols; not written to disk): TruthSource, returns that hit an
  // obstacle pixel, those of them whose hit point is at least the clearance (0.25 m) above the
  // ground under the pixel (the laser saw the part of the object that stands above the
  // vegetation's surface: a grazing ray that meets a rock's side at its foot, or a return from
  // a steep slope, does not count), and the tallest surface in the cell above the ground under
  // the objects (m).
  std::vector<uint8_t> truth_source;
  std::vector<uint16_t> obstacle_returns;
  std::vector<uint16_t> visible_obstacle_returns;
  std::vector<float> object_height;
  float pitch_deg = 0, roll_deg = 0;
  size_t shots = 0;  // laser shots fired (points.size() returned)
};

std::vector<std::string> scene_names();  // urban, rural, forest, test-wall
// Throws std::invalid_argument for an unknown scene or out-of-range options.
SimulatedScan simulate_scan(const ScanSimOptions& options);

// A drive (issue 27 item 6): the sensor moves along the scene's road (rural, forest: the winding
// road or track; urban: the street along x), level, sensor_height_m above the road, at speed_mps,
// one scan every 0.1 s (10 Hz), back and forth over x in [-80, 80] m (a U-turn at each end) so
// that any number of frames stays inside the scene. `movers` cars (4.5 x 1.8 x 1.5 m) drive
// the other way 3 m to the left of the route, passing the vehicle every 80 m / (2 v): each is
// stamped into the scene for its frame only, so a scan sees it where it is now.
// Per frame: the points (sensor frame), the sensor-to-world pose (row-major 3 x 4; world = the
// scene's level frame) and a SemanticKITTI raw label a point: road 40, rough 72 (terrain),
// obstacles by what was hit (car 10, a moving car 252, wall 50, trunk 71, bush 70, post 80,
// rock and steep ground 51), so that `vkterrain truth` and the scoring of real sequences apply.
struct DriveSimOptions {
  ScanSimOptions scan;  // scene, seed, sensor, range, density (attitude is not used: level)
  int frames = 10;
  float speed_mps = 10.0f;
  int movers = 1;
};
struct DriveFrame {
  int index = 0;
  io::PointCloud points;
  std::vector<uint32_t> labels;   // SemanticKITTI raw ids, one a point
  std::array<double, 12> pose{};  // sensor-to-world, row-major 3 x 4
  double time_s = 0;
};
// Calls each(frame) for every frame in order. Throws std::invalid_argument for bad options.
void simulate_drive(const DriveSimOptions& options,
                    const std::function<void(const DriveFrame&)>& each);
// Writes a SemanticKITTI sequence folder into DIR: velodyne/NNNNNN.bin, labels/NNNNNN.label,
// poses.txt (camera-0 poses, KITTI's convention, through calib.txt's Tr: a KITTI-like
// velodyne-to-camera rotation), calib.txt, times.txt, and sensor_poses.txt (the same poses as
// sensor-to-world lines, the --poses FILE form). Returns the frames written.
int write_simulated_drive(const std::string& dir, const DriveSimOptions& options);

// Writes DIR/scan.bin, DIR/truth.npy (uint8 rows x cols) and DIR/truth.png
// (io::write_class_picture; creates DIR).
void write_simulated_scan(const std::string& dir, const SimulatedScan& scan);

}  // namespace vkt::sim
