// `--sensor NAME|auto` (issue 28 item 1) and, with the ground plane, `--sensor-height` and
// `--sensor-tilt` (item 2) for pipeline A's classify. Kept apart from classify's own flags so that
// it moves as one piece into the one definition of classify's options (host/mrf/classify_options,
// branch `house`) once that lands: add_sensor_flags() is all a command calls.
#pragma once
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <span>
#include <string>

#include "host/io/point_cloud.h"

namespace vkt::cli {

struct SensorFlags {
  std::string sensor = "auto";  // a sensor table name, or auto: told from the scan
};

// Adds --sensor to `app`, bound to `flags` (a name the table lacks: exit 2).
void add_sensor_flags(CLI::App* app, SensorFlags& flags);

// `sensor` of classify's --json: the sensor given, or the one detected from the points (and the
// ring ids, when the file has them): {name, source, method, beams, matched, match_distance,
// elevation_min_deg, elevation_max_deg}; name is null where no table entry matches.
nlohmann::json sensor_report(const SensorFlags& flags, std::span<const io::Point> points,
                             std::span<const uint16_t> rings = {});

}  // namespace vkt::cli
