// SPDX-License-Identifier: Apache-2.0
// The frame pipeline A's features are computed in (issue 28 items 2 and 3): the sensor that took
// the scan and the ground plane under it, found per scan (or given), then
//   - the scan levelled to that plane: each point's z becomes its height above the plane,
//     (z - (a x + b y + c)) / |(-a, -b, 1)|, x and y kept (a shear, not a rotation: the cells stay
//     the sensor frame's, where truth grids and outputs live; at 3 degrees of tilt a rotation
//     would move x by 0.14 %), so no sensor height or level mounting is left in a height;
//   - the returns the sensor can put in each cell of level ground at that range (beam layout and
//     azimuth resolution, expected_ground_returns), whose inverse scales the count_ratio feature.
//
//   sensors::ScanFrame f = sensors::find_scan_frame(points, rings, setup);
//   sensors::level_to_ground(points, f, levelled);          // z: height above the ground plane
//   sensors::count_scale_table(f, grid, scale);             // 1 / expected returns per cell
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "host/sensors/ground_plane.h"
#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"

namespace vkt::sensors {

inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();

// What the user says about the sensor (classify's --sensor, --sensor-height, --sensor-tilt and
// their Python keywords); NaN: found from each scan.
struct SensorSetup {
  std::string sensor = "auto";                   // a sensor table name, or auto: told from the scan
  double height_m = kUnset;                      // the sensor's height above the ground
  double roll_deg = kUnset, pitch_deg = kUnset;  // both or neither (ground_plane.h conventions)
  bool height_given() const { return std::isfinite(height_m); }
  bool tilt_given() const { return std::isfinite(roll_deg) && std::isfinite(pitch_deg); }
  // Throws std::invalid_argument naming the bad value (an unknown sensor, a height outside
  // [0.01, 10] m, a tilt outside +-45 degrees or only one of roll and pitch).
  void validate() const;
};

struct ScanFrame {
  const SensorSpec* sensor = nullptr;  // given or detected; nullptr: no known sensor matched
  bool detected = false;               // sensor told from the scan (auto)
  SensorDetection detection;           // what auto found (when detected)
  GroundPlane plane;                   // the estimate (when height or tilt was not given)
  bool estimated = false;              // estimate_ground_plane ran
  // What the features use: given values, else the estimate's; where the scan holds too little
  // ground (plane.found false) and nothing was given: level, at the fallback height.
  double height_m = 0, roll_deg = 0, pitch_deg = 0;
  bool fallback = false;               // the height is the 2nd percentile of near points' depth
  bool detection_reused = false;       // auto: an earlier scan's detection of the stream
  double sensor_ms = 0, plane_ms = 0;  // time of detection and of the estimate
};

// `known`: with setup.sensor auto, an earlier scan's detection to use instead of detecting
// again (a stream's scans come from one sensor: SensorRedetect says when to look again).
ScanFrame find_scan_frame(std::span<const io::Point> points, std::span<const uint16_t> rings,
                          const SensorSetup& setup, const SensorDetection* known = nullptr);
// The same into `frame` (every field set), whose detection's storage is reused: a stream that
// reuses its detection allocates nothing here (TerrainClassifier's every scan).
void find_scan_frame(std::span<const io::Point> points, std::span<const uint16_t> rings,
                     const SensorSetup& setup, const SensorDetection* known, ScanFrame& frame);

// When a stream of scans (TerrainClassifier) tells its sensor again with --sensor auto: the
// first scan, every kEvery-th scan after the last detection, and any scan whose point count
// is off the detected scan's by more than kCountChange (relative) or whose ring ids appear or
// vanish. Between them the detection is reused (telling a sensor costs a few ms a scan:
// perf/results/sensors.md).
struct SensorRedetect {
  static constexpr int kEvery = 64;
  static constexpr double kCountChange = 0.25;
  bool have = false;
  int since = 0;  // scans since the detection
  size_t points = 0;
  bool rings = false;
  SensorDetection detection;
  // The detection to reuse for this scan, or nullptr to detect; counts the scan.
  const SensorDetection* reuse(size_t scan_points, bool scan_rings);
  void remember(const SensorDetection& d, size_t scan_points, bool scan_rings);
};

// out = in with z replaced by the height above the frame's ground plane (out's storage reused).
void level_to_ground(std::span<const io::Point> in, const ScanFrame& frame,
                     std::vector<io::Point>& out);

// Expected returns of `sensor`, mounted height_m above level ground, in a cell of side cell_m
// whose centre lies at horizontal range range_m, where a beam reaches it: the azimuth steps
// across the cell times the beams that land on its radial extent (beam density in elevation,
// from the table's spacing, times the elevation the cell subtends), at least one (a cell a ring
// crosses holds that ring's returns, however sparse the rings). 0 where no beam reaches the
// ground there.
double expected_ground_returns(const SensorSpec& sensor, double height_m, double range_m,
                               double cell_m);

// The smallest expected count count_ratio divides by: a cell no beam's ground pattern reaches
// (under the lowest beam, beyond the highest) can still hold an obstacle's returns.
inline constexpr double kMinExpectedReturns = 0.5;

// Per cell (row-major, the grid's cells): 1 / max(expected returns, kMinExpectedReturns) as
// float, the factor of the count_ratio feature (cell_feature_table.h); every entry NaN where the
// frame has no known sensor or no positive height (count_ratio is then a feature the scan lacks).
void count_scale_table(const ScanFrame& frame, const grid::GridSpec& grid, std::vector<float>& out);

// One scan in the ground frame, as a classifier of a ground-frame model sees it (training
// computes its features from this, so that they are the classifier's).
struct FramedScan {
  ScanFrame frame;
  io::PointCloud points;           // levelled to the frame's ground plane
  std::vector<float> count_scale;  // count_scale_table
};
FramedScan frame_scan(std::span<const io::Point> points, std::span<const uint16_t> rings,
                      const SensorSetup& setup, const grid::GridSpec& grid);

}  // namespace vkt::sensors
