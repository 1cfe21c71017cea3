#include "host/sim/drive_sim.h"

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
          {"roof_resonance_s", n.roof_resonance_s}};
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
  drive::Road road = drive::plan_road(config.seed, log.duration_s * 20.0 + 200.0, nz);
  log.stretches = road.stretches;
  log.nuisances = to_json(nz);

  drive::Motion motion = drive::drive_vehicle(road, config.seed, log.duration_s, log.accel_hz);
  drive::drive_suspension(road, log.accel_lateral_m, motion);
  drive::simulate_accelerometer(motion, nz, config.seed, log);
  drive::simulate_gps(motion, config.seed, log);
  drive::simulate_lrf_down(road, motion, config.seed, log);
  drive::simulate_lrf_fwd(road, motion, nz, config.seed, log);
  drive::simulate_camera(road, motion, nz, config.seed, log);

  // Only the stretches the drive reached.
  while (log.stretches.size() > 4 && log.stretches.back().start_m > motion.s_end)
    log.stretches.pop_back();
  drive::record_truth(road, motion, log);
  return log;
}

}  // namespace vkt::sim
