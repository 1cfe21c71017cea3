// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/sensor_flags.h"

#include <cstdlib>
#include <cmath>
#include <vector>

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

sensors::SensorSetup SensorFlags::setup() const {
  sensors::SensorSetup s;
  s.sensor = sensor;
  if (height_m) s.height_m = *height_m;
  if (tilt) s.roll_deg = (*tilt)[0], s.pitch_deg = (*tilt)[1];
  return s;
}

nlohmann::json ground_plane_report(const SensorFlags& flags, const sensors::ScanFrame& f) {
  const sensors::GroundPlane& g = f.plane;
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  auto estimate = [&](double v) { return f.estimated && g.found ? number(v) : nlohmann::json(); };
  nlohmann::json j{{"height_m", flags.height_m ? number(*flags.height_m) : estimate(g.height_m)},
                   {"roll_deg", flags.tilt ? number((*flags.tilt)[0]) : estimate(g.roll_deg)},
                   {"pitch_deg", flags.tilt ? number((*flags.tilt)[1]) : estimate(g.pitch_deg)},
                   {"height_source", flags.height_m ? "given" : "estimated"},
                   {"tilt_source", flags.tilt ? "given" : "estimated"},
                   {"fallback", f.fallback},
                   {"ms", f.plane_ms}};
  if (f.fallback) j["fallback_height_m"] = f.height_m;
  if (f.estimated) {
    j["found"] = g.found;
    j["bins"] = g.bins;
    j["support"] = g.support;
  }
  return j;
}

nlohmann::json sensor_report(const SensorFlags& flags, const sensors::ScanFrame& f) {
  if (flags.sensor != "auto") return {{"name", flags.sensor}, {"source", "given"}};
  const sensors::SensorDetection& d = f.detection;
  nlohmann::json j{{"source", "detected"},
                   {"method", d.method},
                   {"beams", d.beams_deg.size()},
                   {"matched", d.matched},
                   {"ms", f.sensor_ms}};
  j["name"] = d.matched ? nlohmann::json(d.closest->name) : nlohmann::json(nullptr);
  if (d.closest) {
    j["closest"] = d.closest->name;
    j["match_distance"] = d.match_distance;
    j["elevation_min_deg"] = d.beams_deg.front();
    j["elevation_max_deg"] = d.beams_deg.back();
  }
  return j;
}

nlohmann::json remission_report(const io::RemissionScale& scale) {
  return {{"source", scale.source},
          {"input", scale.input},
          {"divisor", scale.divisor},
          {"input_max", scale.input_max}};
}

std::string remission_key(const io::RemissionScale& scale) {
  return scale.source + " " + scale.input;
}

}  // namespace vkt::cli
