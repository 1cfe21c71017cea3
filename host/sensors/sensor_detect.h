// SPDX-License-Identifier: Apache-2.0
// Which sensor took a scan (issue 28 item 1, `--sensor auto`): the beams are found from the scan
// itself, then matched to the sensor table (sensor_table.h).
//   - With ring ids (a PCD `ring` field, or the rows of an organised cloud): one beam per ring
//     that holds points, at the median elevation of its points.
//   - Without: the peaks of the histogram of point elevations, atan2(z, horizontal range), in
//     the sensor frame (a beam's elevation does not change with the mounting's tilt there).
// Only points at least kMinDetectRangeM away count: near returns of a multi-laser head lie off
// the beam's nominal angle by the laser's offset from the axis (cm over a few metres).
// The match: the table's sensor whose beams inside the observed elevation span are as many as
// the beams found, penalising beams found outside its field of view (an upward beam that sees
// only sky returns nothing, so the observed span can be narrower than the sensor's field).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/io/point_cloud.h"
#include "host/sensors/sensor_table.h"

namespace vkt::sensors {

inline constexpr float kMinDetectRangeM = 3.0f;
// A match this far off (match_distance) or further is reported as no known sensor.
inline constexpr double kMaxMatchDistance = 0.5;

struct SensorDetection {
  const SensorSpec* closest = nullptr;  // nearest table entry (nullptr when no beam was found)
  bool matched = false;                 // closest is within kMaxMatchDistance
  std::string method;                   // "ring field" or "elevation histogram"
  std::vector<float> beams_deg;         // the beams found, ascending
  double match_distance = 0;
};

// `rings` is empty or holds one ring id per point.
SensorDetection detect_sensor(std::span<const io::Point> points,
                              std::span<const uint16_t> rings = {});

// The match alone (tests, and what detect_sensor does after finding the beams).
double match_distance(const std::vector<float>& beams_deg, const SensorSpec& sensor);

}  // namespace vkt::sensors
