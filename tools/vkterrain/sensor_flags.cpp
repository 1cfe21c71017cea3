// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/sensor_flags.h"

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <vector>

#include "host/sensors/ground_plane.h"
#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"

namespace vkt::cli {

// A finite number in [low, high] (CLI::Range lets NaN through: every comparison with it fails).
CLI::Validator finite_in(double low, double high) {
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        char* end = nullptr;
        double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < low || v > high)
          return "'" + text + "' is not a number in [" + CLI::detail::to_string(low) + ", " +
                 CLI::detail::to_string(high) + "]";
        return "";
      },
      "NUMBER");
}

void add_sensor_flags(CLI::App* app, SensorFlags& flags) {
  std::vector<std::string> names{"auto"};
  for (const auto& s : sensors::sensor_table()) names.push_back(s.name);
  app->add_option("--sensor", flags.sensor,
                  "the lidar: auto (told from the scan's beams or ring field) or one of " +
                      sensors::sensor_names())
      ->check(CLI::IsMember(names))
      ->capture_default_str();
  app->add_option("--sensor-height", flags.height_m,
                  "the sensor's height above the ground (m; default: estimated from each scan)")
      ->check(finite_in(0.01, 10.0));
  app->add_option("--sensor-tilt", flags.tilt,
                  "the sensor's roll and pitch against the ground, ROLL,PITCH in degrees (pitch > "
                  "0: nose down; default: estimated from each scan)")
      ->delimiter(',')
      ->expected(2)
      ->check(finite_in(-45.0, 45.0));
}

nlohmann::json ground_plane_report(const SensorFlags& flags, std::span<const io::Point> points) {
  const auto start = std::chrono::steady_clock::now();
  sensors::GroundPlane g;
  if (!flags.height_m || !flags.tilt) g = sensors::estimate_ground_plane(points);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json j{{"height_m", number(flags.height_m ? *flags.height_m : g.height_m)},
                   {"roll_deg", number(flags.tilt ? (*flags.tilt)[0] : g.roll_deg)},
                   {"pitch_deg", number(flags.tilt ? (*flags.tilt)[1] : g.pitch_deg)},
                   {"height_source", flags.height_m ? "given" : "estimated"},
                   {"tilt_source", flags.tilt ? "given" : "estimated"},
                   {"ms", ms}};
  if (!flags.height_m || !flags.tilt) {
    j["found"] = g.found;
    j["bins"] = g.bins;
    j["support"] = g.support;
  }
  return j;
}

nlohmann::json sensor_report(const SensorFlags& flags, std::span<const io::Point> points,
                             std::span<const uint16_t> rings) {
  if (flags.sensor != "auto") return {{"name", flags.sensor}, {"source", "given"}};
  const auto start = std::chrono::steady_clock::now();
  sensors::SensorDetection d = sensors::detect_sensor(points, rings);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j{{"source", "detected"},
                   {"method", d.method},
                   {"beams", d.beams_deg.size()},
                   {"matched", d.matched},
                   {"ms", ms}};
  j["name"] = d.matched ? nlohmann::json(d.closest->name) : nlohmann::json(nullptr);
  if (d.closest) {
    j["closest"] = d.closest->name;
    j["match_distance"] = d.match_distance;
    j["elevation_min_deg"] = d.beams_deg.front();
    j["elevation_max_deg"] = d.beams_deg.back();
  }
  return j;
}

}  // namespace vkt::cli
