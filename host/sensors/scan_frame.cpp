// SPDX-License-Identifier: Apache-2.0
#include "host/sensors/scan_frame.h"

#include <algorithm>
#include <chrono>
#include <numbers>
#include <stdexcept>

namespace vkt::sensors {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

constexpr double kDeg = std::numbers::pi / 180.0;

// The plane z = a x + b y + c under a sensor at height h with roll and pitch (degrees), the
// inverse of ground_plane.cpp's from_plane: pitch = asin(a / |n|), roll = atan(-b), height =
// -c / |n| with |n| = sqrt(1 + a^2 + b^2).
struct Plane {
  double a, b, c, norm;
};
Plane plane_of(double height, double roll_deg, double pitch_deg) {
  const double b = -std::tan(roll_deg * kDeg);
  const double a = std::tan(pitch_deg * kDeg) * std::sqrt(1.0 + b * b);
  const double norm = std::sqrt(1.0 + a * a + b * b);
  return {a, b, -height * norm, norm};
}

// Where the ground plane was not found (too few bins see ground: a scan in a crowd, a wall
// close by): the sensor level, at the depth of the lowest near returns (2nd percentile of the
// points 2-20 m away); 0 without any.
double fallback_height(std::span<const io::Point> points) {
  std::vector<float> z;
  for (const io::Point& p : points) {
    const float r2 = p.x * p.x + p.y * p.y;
    if (r2 >= 4.0f && r2 <= 400.0f && std::isfinite(p.z)) z.push_back(p.z);
  }
  if (z.empty()) return 0.0;
  auto k = z.begin() + std::ptrdiff_t(z.size() / 50);
  std::nth_element(z.begin(), k, z.end());
  return std::max(0.0, -double(*k));
}

// Beams per radian of elevation at elevation e (radians) of the sorted beam table: one over the
// spacing of the two beams around e (at least 0.05 degree: beams closer than that act as one),
// 0 further than half a spacing beyond the outermost beams.
double beam_density(const std::vector<double>& beams, double e) {
  const size_t m = beams.size();
  if (m < 2) return 0.0;
  const double floor_spacing = 0.05 * kDeg;
  auto spacing = [&](size_t i) { return std::max(beams[i + 1] - beams[i], floor_spacing); };
  if (e < beams[0]) return e >= beams[0] - 0.5 * spacing(0) ? 1.0 / spacing(0) : 0.0;
  if (e >= beams[m - 1])
    return e <= beams[m - 1] + 0.5 * spacing(m - 2) ? 1.0 / spacing(m - 2) : 0.0;
  const size_t i = size_t(std::upper_bound(beams.begin(), beams.end(), e) - beams.begin()) - 1;
  return 1.0 / spacing(std::min(i, m - 2));
}

// A beam's ring puts `across` returns in every cell it crosses, however far apart the rings lie:
// where fewer than one beam lands on a cell's radial extent (a VLP-16 beyond 3 m, an HDL-64E
// beyond about 15 m), a cell that a ring crosses holds one ring's returns and the cells between
// rings none, so the returns the sensor puts in a cell it reaches are one ring's, not the
// average over rings and gaps.
double expected_returns(const std::vector<double>& beams, int azimuth_steps, double height,
                        double range, double cell) {
  const double rho = std::max(range, 0.5 * cell);
  const double elevation = -std::atan2(height, rho);  // where level ground is seen at rho
  const double across = cell / (2.0 * std::numbers::pi * rho) * double(azimuth_steps);
  const double subtended = height / (rho * rho + height * height) * cell;  // d(elevation)/d(rho)
  const double beams_on_cell = beam_density(beams, elevation) * subtended;
  return beams_on_cell > 0.0 ? across * std::max(1.0, beams_on_cell) : 0.0;
}

std::vector<double> sorted_beams(const SensorSpec& s) {
  std::vector<double> b;
  for (float e : s.elevations_deg) b.push_back(double(e) * kDeg);
  std::sort(b.begin(), b.end());
  return b;
}

}  // namespace

void SensorSetup::validate() const {
  if (sensor != "auto" && !find_sensor(sensor))
    throw std::invalid_argument("sensor: '" + sensor + "' is not auto or one of " + sensor_names());
  if (!std::isnan(height_m) && !(height_m >= 0.01 && height_m <= 10.0))
    throw std::invalid_argument("sensor_height: must be in [0.01, 10] m, got " +
                                std::to_string(height_m));
  if (std::isnan(roll_deg) != std::isnan(pitch_deg))
    throw std::invalid_argument("sensor_tilt: give both roll and pitch, or neither");
  for (double t : {roll_deg, pitch_deg})
    if (!std::isnan(t) && !(t >= -45.0 && t <= 45.0))
      throw std::invalid_argument("sensor_tilt: roll and pitch must be in [-45, 45] degrees, got " +
                                  std::to_string(t));
}

ScanFrame find_scan_frame(std::span<const io::Point> points, std::span<const uint16_t> rings,
                          const SensorSetup& setup, const SensorDetection* known) {
  ScanFrame f;
  find_scan_frame(points, rings, setup, known, f);
  return f;
}

void find_scan_frame(std::span<const io::Point> points, std::span<const uint16_t> rings,
                     const SensorSetup& setup, const SensorDetection* known, ScanFrame& f) {
  SensorDetection kept = std::move(f.detection);  // its string's and vector's storage
  f = ScanFrame{};
  f.detection = std::move(kept);
  auto t = std::chrono::steady_clock::now();
  if (setup.sensor == "auto") {
    f.detected = true;
    f.detection_reused = known != nullptr;
    if (known)
      f.detection = *known;  // copied into the kept storage
    else
      f.detection = detect_sensor(points, rings);
    f.sensor = f.detection.matched ? f.detection.closest : nullptr;
  } else {
    f.detection.closest = nullptr;  // as a fresh frame's: no detection
    f.detection.matched = false;
    f.detection.method.clear();
    f.detection.beams_deg.clear();
    f.detection.match_distance = 0;
    f.sensor = find_sensor(setup.sensor);
  }
  f.sensor_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  if (!setup.height_given() || !setup.tilt_given()) {
    f.estimated = true;
    f.plane = estimate_ground_plane(points);
  }
  f.plane_ms = ms_since(t);
  const bool found = f.estimated && f.plane.found;
  f.fallback = !setup.height_given() && !found;
  f.height_m = setup.height_given() ? setup.height_m
               : found              ? f.plane.height_m
                                    : fallback_height(points);
  f.roll_deg = setup.tilt_given() ? setup.roll_deg : found ? f.plane.roll_deg : 0.0;
  f.pitch_deg = setup.tilt_given() ? setup.pitch_deg : found ? f.plane.pitch_deg : 0.0;
}

const SensorDetection* SensorRedetect::reuse(size_t scan_points, bool scan_rings) {
  if (!have || scan_rings != rings || since + 1 >= kEvery) return nullptr;
  const double change =
      std::abs(double(scan_points) - double(points)) / std::max(1.0, double(points));
  if (change > kCountChange) return nullptr;
  ++since;
  return &detection;
}

void SensorRedetect::remember(const SensorDetection& d, size_t scan_points, bool scan_rings) {
  have = true;
  since = 0;
  points = scan_points;
  rings = scan_rings;
  detection = d;
}

void level_to_ground(std::span<const io::Point> in, const ScanFrame& frame,
                     std::vector<io::Point>& out) {
  const Plane q = plane_of(frame.height_m, frame.roll_deg, frame.pitch_deg);
  const double inv = 1.0 / q.norm;
  out.resize(in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    const io::Point& p = in[i];
    out[i] = p;
    out[i].z = float((double(p.z) - (q.a * p.x + q.b * p.y + q.c)) * inv);
  }
}

double expected_ground_returns(const SensorSpec& sensor, double height_m, double range_m,
                               double cell_m) {
  return expected_returns(sorted_beams(sensor), sensor.azimuth_steps, height_m, range_m, cell_m);
}

void count_scale_table(const ScanFrame& frame, const grid::GridSpec& grid,
                       std::vector<float>& out) {
  const int n = grid.cells_per_side();
  out.assign(size_t(n) * size_t(n), std::numeric_limits<float>::quiet_NaN());
  if (!frame.sensor || !(frame.height_m > 0.0)) return;
  const std::vector<double> beams = sorted_beams(*frame.sensor);
  const double cell = double(grid.cell_m);
  // The range of cell (r, c) depends on |n - 1 - 2r| and |n - 1 - 2c| only (cell_range): one
  // value per quadrant cell, mirrored to the other three.
  const int h = n / 2 + 1;
  std::vector<float> quadrant(size_t(h) * size_t(h), -1.0f);
  for (int r = 0; r < n; ++r) {
    const int ri = std::abs(n - 1 - 2 * r);
    for (int c = 0; c < n; ++c) {
      const int ci = std::abs(n - 1 - 2 * c);
      float& q = quadrant[size_t(ri / 2) * size_t(h) + size_t(ci / 2)];
      if (q < 0.0f) {
        const double range = std::sqrt(double(ri) * ri + double(ci) * ci) * 0.5 * cell;
        const double e =
            expected_returns(beams, frame.sensor->azimuth_steps, frame.height_m, range, cell);
        q = float(1.0 / std::max(e, kMinExpectedReturns));
      }
      out[size_t(r) * size_t(n) + size_t(c)] = q;
    }
  }
}

FramedScan frame_scan(std::span<const io::Point> points, std::span<const uint16_t> rings,
                      const SensorSetup& setup, const grid::GridSpec& grid) {
  FramedScan f;
  f.frame = find_scan_frame(points, rings, setup);
  level_to_ground(points, f.frame, f.points);
  count_scale_table(f.frame, grid, f.count_scale);
  return f;
}

}  // namespace vkt::sensors
