#include "tools/vkterrain/sensor_flags.h"

#include <cmath>
#include <vector>

#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"

namespace vkt::cli {

void add_sensor_flags(CLI::App* app, SensorFlags& flags) {
  std::vector<std::string> names{"auto"};
  for (const auto& s : sensors::sensor_table()) names.push_back(s.name);
  app->add_option("--sensor", flags.sensor,
                  "the lidar: auto (told from the scan's beams or ring field) or one of " +
                      sensors::sensor_names())
      ->check(CLI::IsMember(names))
      ->capture_default_str();
}

nlohmann::json sensor_report(const SensorFlags& flags, std::span<const io::Point> points,
                             std::span<const uint16_t> rings) {
  if (flags.sensor != "auto") return {{"name", flags.sensor}, {"source", "given"}};
  sensors::SensorDetection d = sensors::detect_sensor(points, rings);
  nlohmann::json j{{"source", "detected"},
                   {"method", d.method},
                   {"beams", d.beams_deg.size()},
                   {"matched", d.matched}};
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
