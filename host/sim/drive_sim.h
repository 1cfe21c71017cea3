// SPDX-License-Identifier: Apache-2.0
// The drive simulator of pipeline B (seed 001 Sec. 2 and 4.2): a vehicle driving over
// stretches of asphalt, concrete, grass and gravel with turns, starts and stops, logging the
// sensors of 001's CRUISE vehicle, time-stamped, with ground truth per road position.
//
// Road surface: height h(s, l) at path position s (m) and lateral offset l (m, left > 0) =
//   ISO 8608 longitudinal profile (one class per stretch, road_models.h)
// + isotropic short-wavelength texture: a sum of 64 random plane waves per stretch, PSD ~ n^-1.5
//   between the terrain's band limits, RMS per terrain (drawn per stretch, so terrains overlap)
// + concrete: jointed slabs of 4-6 m, faulted (sawtooth, 2.5 +- 1 mm), curled (0.5-1.5 mm) and a
//   sealed 1 cm x 4 mm gap at each joint (plan_road).
// Stretch lengths are multiples of the 4 m patch, so each road patch has one true terrain.
//
// Vehicle (reference point = rear axle, on the path): speed per stretch as 001 Sec. 4.2
// (asphalt 20-70 km/h, concrete 20-40, grass 20-30, gravel 18-22), slower in turns
// (lateral acceleration <= 2.5 m/s^2), stops of 1-3 s with probability 0.3 per stretch,
// acceleration <= 1.5 m/s^2, braking <= 3 m/s^2.
//
// Sensors (longitudinal offsets are of the sensor's footprint from the reference point):
//   accelerometer  1000 Hz, on the sprung side of the rear-left suspension (lateral +0.7 m),
//                  quarter car driven by the road under the tyre (5 cm tyre envelope),
//                  noise 0.03 m/s^2; engine, wind and wheel-track defects (NuisanceConfig)
//   GPS speed      10 Hz, noise 0.1 m/s (clipped at 0), and x, y positions (noise 0.5 m)
//   lrf_down       50 Hz, 541 ranges over -135..135 deg by 0.5 (0 = straight down, > 0 towards
//                  the left), 2.2 m above the road on the rear frame (footprint -0.8 m), body
//                  heave included, noise 1 mm plus sunlight noise (NuisanceConfig), quantised
//                  to 1 mm; 0 = no return
//   lrf_fwd        75 Hz, 201 ranges over -50..50 deg by 0.5 in a plane tilted 43.5 deg down,
//                  on the roof 1.9 m up, footprint +4.0 m; roof vibration: range noise
//                  3 mm + 4 mm per m/s^2 of body acceleration (+ a speed term) and a pitch
//                  jitter of 2 mrad, both times the roof's resonance (NuisanceConfig);
//                  quantised to 1 mm. The noisiest sensor, as 001 Sec. 3.1 observes.
//   camera         30 fps, 64 x 64 grey pixels of 1 cm looking down (footprint -0.6 m), one
//                  procedural texture per terrain in road coordinates (overlapping frames at
//                  low speed see the same road), brightness x contrast per stretch; shadows,
//                  tunnels, wet/dirty spots, auto-exposure with lag, motion blur of the
//                  exposure time, gain-dependent noise (6 grey levels in sun; NuisanceConfig)
// The drive it returns is host/fusion's DriveLog (files: fusion::write_drive and
// host/fusion/README.md). One function per sensor: drive_sensors.h; the road: drive_road.h.
#pragma once
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "host/fusion/drive_log.h"

namespace vkt::sim {

// How each simulated sensor fails (001 Sec. 3.1 and 4.3.1; host/sim/README.md, "Drive simulator",
// says which observation of 001 each models). Levels are chosen from 001's description and
// physical plausibility, not fitted to any seed's accuracies. `enabled = false` turns them all
// off (sun everywhere at the sunny exposure, uniform texture, no defects, engine or wind, a
// steady roof).
struct NuisanceConfig {
  bool enabled = true;
  // Surface: texture RMS varies along and across the road (wear, repairs): factor
  // exp(texture_variation * (2 n - 1)), n value noise with cells of 5 m x 0.7 m.
  double texture_variation = 0.35;
  // Camera (001: "except the asphalt terrain, image-based approach produced very good rates").
  double shade_cover = 0.35;         // fraction of the road in tree-lined (shaded) sections
  double shade_light = 0.3;          // illumination in a shadow (sun = 1)
  double tunnel_probability = 0.35;  // per asphalt stretch: one underpass/tunnel (001 Sec. 4.2)
  double tunnel_light = 0.08;        // illumination in a tunnel
  double wet_cover = 0.08;           // fraction of the road with wet or dirty spots
  double exposure_sun_ms = 1.0;      // exposure time in full sun; auto-exposure lengthens it
  double exposure_max_ms = 8.0;      //   up to this, then raises the analogue gain
  double exposure_tau_s = 0.3;       // auto-exposure lag (over/under-exposed frames at edges)
  // Accelerometer (001: asphalt "often confused ... to be concrete"; speed dependence).
  double defects_per_100m = 6.0;      // patches, cracks, manholes in the left wheel track
  double defect_depth_m = 0.012;      // their RMS height
  double engine_accel = 0.08;         // m/s^2 at 2000 rpm at the rear suspension (~rpm^2)
  double wind_accel_per_mps = 0.004;  // broadband body noise added per m/s of speed, m/s^2
  // Forward scanner (001: "the tilt angle of LRF1 magnifies the vibration amplitude").
  double roof_noise_per_mps =
      0.0001;                     // range noise per m/s of speed, m (on top of 3 mm + 4 mm/(m/s^2))
  double roof_resonance = 0.75;   // roof vibration x exp(roof_resonance z(t)), z AR(1)
  double roof_resonance_s = 0.7;  //   with this correlation time
  // Downward scanner (001: weakest on concrete, 72.8 %): ambient sunlight on the spot a beam
  // meets adds range noise, this much in full sun (x the illumination, so not in shadows and
  // tunnels), x exp(down_sun_variation z(t)) with z an AR(1) process of correlation time
  // down_sun_s.
  double down_sun_noise_m = 0.0025;  // session 7 (balanced route): 1.5 mm before
  double down_sun_variation = 0.5;
  double down_sun_s = 2.0;
};

struct DriveSimConfig {
  uint64_t seed = 1;
  double minutes = 4.0;   // ~300-400 patches (host/sim/README.md, "Calibration")
  bool write_png = true;  // camera frames as PNG under camera/ besides camera.npy
  // The terrains of the stretches in a shuffled cycle (every 4 stretches hold each terrain once,
  // host/sim/README.md "Calibration"); false: independent draws after the first four (until
  // session 7; kept for comparisons).
  bool balanced_route = true;
  NuisanceConfig nuisance;
};
nlohmann::json to_json(const NuisanceConfig& n);
// "name=value" (a field of NuisanceConfig as to_json names it; `enabled` takes 0 or 1, every
// other value must be finite and >= 0): sets that field. Throws std::invalid_argument naming an
// unknown field or a bad value.
void set_nuisance(NuisanceConfig& n, const std::string& assignment);

fusion::DriveLog simulate_drive(const DriveSimConfig& config);

}  // namespace vkt::sim
