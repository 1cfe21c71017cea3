// SPDX-License-Identifier: Apache-2.0
// `--sensor NAME|auto` (issue 28 item 1) and, with the ground plane, `--sensor-height` and
// `--sensor-tilt` (item 2) for pipeline A's classify, bench scans and train: add_sensor_flags()
// is all a command calls, setup() gives the library's sensors::SensorSetup (what
// mrf::ClassifierOptions::sensor and training take), and the reports come from the
// sensors::ScanFrame the classifier found.
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "host/io/point_cloud.h"
#include "host/io/remission.h"
#include "host/sensors/scan_frame.h"

namespace vkt::cli {

struct SensorFlags {
  std::string sensor = "auto";              // a sensor table name, or auto: told from the scan
  std::optional<double> height_m;           // --sensor-height: else estimated per scan
  std::optional<std::vector<double>> tilt;  // --sensor-tilt ROLL,PITCH (deg): else estimated

  sensors::SensorSetup setup() const;
};

// Adds --sensor, --sensor-height and --sensor-tilt to `app`, bound to `flags` (a name the table
// lacks, a height outside (0, 10] m, a tilt that is not two finite degrees within +-45: exit 2).
void add_sensor_flags(CLI::App* app, SensorFlags& flags);

// `ground_plane` of classify's --json: {height_m, roll_deg, pitch_deg, height_source,
// tilt_source (estimated | given), found, support, bins, ms}; host/sensors/ground_plane.h. The
// values are null where the scan holds too little ground and nothing was given.
// fallback: true where no plane was found and nothing given (the features then use the level
// sensor at the depth of the lowest near returns: scan_frame.h).
nlohmann::json ground_plane_report(const SensorFlags& flags, const sensors::ScanFrame& frame);

// `sensor` of classify's --json: the sensor given, or the one detected from the points (and the
// ring ids, when the file has them): {name, source, method, beams, matched, match_distance,
// elevation_min_deg, elevation_max_deg}; name is null where no table entry matches.
nlohmann::json sensor_report(const SensorFlags& flags, const sensors::ScanFrame& frame);

// `remission_scale` of classify's --json: what was done to the scan's remission at read time
// (host/io/remission.h): {source (intensity | reflectivity), input (0-1 | 0-255 | 0-65535),
// divisor, input_max}.
nlohmann::json remission_report(const io::RemissionScale& scale);
// A run over many scans counts them by "SOURCE INPUT" in `remission_scales` ("intensity 0-1": 24).
std::string remission_key(const io::RemissionScale& scale);

}  // namespace vkt::cli
