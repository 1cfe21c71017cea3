// SPDX-License-Identifier: Apache-2.0
#include "host/sim/drive_sim.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "host/sim/drive_road.h"
#include "host/sim/drive_sensors.h"

namespace vkt::sim {

nlohmann::json to_json(const NuisanceConfig& n) {
  return {{"enabled", n.enabled},
          {"texture_variation", n.texture_variation},
          {"shade_cover", n.shade_cover},
          {"shade_light", n.shade_light},
          {"tunnel_probability", n.tunnel_probability},
          {"tunnel_light", n.tunnel_light},
          {"wet_cover", n.wet_cover},
          {"exposure_sun_ms", n.exposure_sun_ms},
          {"exposure_max_ms", n.exposure_max_ms},
          {"exposure_tau_s", n.exposure_tau_s},
          {"defects_per_100m", n.defects_per_100m},
          {"defect_depth_m", n.defect_depth_m},
          {"engine_accel", n.engine_accel},
          {"wind_accel_per_mps", n.wind_accel_per_mps},
          {"roof_noise_per_mps", n.roof_noise_per_mps},
          {"roof_resonance", n.roof_resonance},
          {"roof_resonance_s", n.roof_resonance_s},
          {"down_sun_noise_m", n.down_sun_noise_m},
          {"down_sun_variation", n.down_sun_variation},
          {"down_sun_s", n.down_sun_s}};
}

void set_nuisance(NuisanceConfig& n, const std::string& assignment) {
  size_t eq = assignment.find('=');
  if (eq == std::string::npos)
    throw std::invalid_argument("--nuisance " + assignment + ": expected NAME=VALUE");
  std::string name = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  nlohmann::json j = to_json(n);
  if (!j.contains(name)) {
    std::string known;
    for (const auto& [k, v] : j.items()) known += (known.empty() ? "" : ", ") + k;
    throw std::invalid_argument("--nuisance " + name + ": unknown (known: " + known + ")");
  }
  char* end = nullptr;
  double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < 0 ||
      (name == "enabled" && v != 0 && v != 1))
    throw std::invalid_argument("--nuisance " + name + ": bad value '" + text + "'" +
                                (name == "enabled" ? " (0 or 1)" : " (finite, >= 0)"));
  bool set = false;
#define VKT_NUISANCE_FIELD(f) \
  if (name == #f) n.f = decltype(n.f)(v), set = true;
  VKT_NUISANCE_FIELD(enabled)
  VKT_NUISANCE_FIELD(texture_variation)
  VKT_NUISANCE_FIELD(shade_cover)
  VKT_NUISANCE_FIELD(shade_light)
  VKT_NUISANCE_FIELD(tunnel_probability)
  VKT_NUISANCE_FIELD(tunnel_light)
  VKT_NUISANCE_FIELD(wet_cover)
  VKT_NUISANCE_FIELD(exposure_sun_ms)
  VKT_NUISANCE_FIELD(exposure_max_ms)
  VKT_NUISANCE_FIELD(exposure_tau_s)
  VKT_NUISANCE_FIELD(defects_per_100m)
  VKT_NUISANCE_FIELD(defect_depth_m)
  VKT_NUISANCE_FIELD(engine_accel)
  VKT_NUISANCE_FIELD(wind_accel_per_mps)
  VKT_NUISANCE_FIELD(roof_noise_per_mps)
  VKT_NUISANCE_FIELD(roof_resonance)
  VKT_NUISANCE_FIELD(roof_resonance_s)
  VKT_NUISANCE_FIELD(down_sun_noise_m)
  VKT_NUISANCE_FIELD(down_sun_variation)
  VKT_NUISANCE_FIELD(down_sun_s)
#undef VKT_NUISANCE_FIELD
  if (!set) throw std::logic_error("set_nuisance: " + name + " is in to_json but not settable");
}

fusion::DriveLog simulate_drive(const DriveSimConfig& config) {
  if (!(config.minutes > 0) || config.minutes > 120)
    throw std::invalid_argument("simulate drive: --minutes must be in (0, 120]");
  fusion::DriveLog log;
  log.seed = config.seed;
  log.duration_s = config.minutes * 60.0;
  log.down_geo = drive::down_geometry();
  log.fwd_geo = drive::forward_geometry();
  const NuisanceConfig& nz = config.nuisance;
  drive::Road road =
      drive::plan_road(config.seed, log.duration_s * 20.0 + 200.0, nz, config.balanced_route);
  log.stretches = road.stretches;
  log.nuisances = to_json(nz);

  drive::Motion motion = drive::drive_vehicle(road, config.seed, log.duration_s, log.accel_hz);
  drive::drive_suspension(road, log.accel_lateral_m, motion);
  drive::simulate_accelerometer(motion, nz, config.seed, log);
  drive::simulate_gps(motion, config.seed, log);
  drive::simulate_lrf_down(road, motion, nz, config.seed, log);
  drive::simulate_lrf_fwd(road, motion, nz, config.seed, log);
  drive::simulate_camera(road, motion, nz, config.seed, log);

  // Only the stretches the drive reached.
  while (log.stretches.size() > 4 && log.stretches.back().start_m > motion.s_end)
    log.stretches.pop_back();
  drive::record_truth(road, motion, log);
  return log;
}

}  // namespace vkt::sim
