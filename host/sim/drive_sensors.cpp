// SPDX-License-Identifier: Apache-2.0
#include "host/sim/drive_sensors.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "host/common/units.h"
#include "host/fusion/road_models.h"

namespace vkt::sim::drive {

size_t Motion::step_at(double t) const {
  return std::min(steps() - 1, size_t(std::llround(t / dt)));
}

Motion drive_vehicle(const Road& road, uint64_t seed, double duration_s, double rate_hz) {
  // Speed limits on a 1 m grid: the stretch's target, turns (lateral acceleration 2.5 m/s^2),
  // then braking (3 m/s^2) backwards so that every limit is reachable.
  const double a_acc = 1.5, a_brake = 3.0, a_lat = 2.5;
  size_t metres = size_t(road.stretches.back().end_m) + 1;
  std::vector<double> vmax(metres);
  for (size_t m = 0; m < metres; ++m) {
    const Stretch& st = road.stretches[road.stretch_index(double(m))];
    double v = st.target_kmh / 3.6, kappa = std::fabs(road.kappa(double(m)));
    if (kappa > 0) v = std::min(v, std::sqrt(a_lat / kappa));
    vmax[m] = v;
  }
  for (size_t m = metres - 1; m-- > 0;)
    vmax[m] = std::min(vmax[m], std::sqrt(vmax[m + 1] * vmax[m + 1] + 2 * a_brake));

  Motion mo;
  mo.dt = 1.0 / rate_hz;
  const double dt = mo.dt;
  size_t steps = size_t(duration_s * rate_hz);
  mo.s.resize(steps);
  mo.v.resize(steps);
  mo.x.resize(steps);
  mo.y.resize(steps);
  double s = 0, v = 0, heading = 0, x = 0, y = 0, wait = 0;
  size_t next_stop = 0;
  auto stop_position = [&](size_t k) { return road.stretches[k].stop_at_m; };
  Rng plan_wait(seed, kPlan + 100);
  for (size_t i = 0; i < steps; ++i) {
    while (next_stop < road.stretches.size() &&
           (stop_position(next_stop) < 0 || stop_position(next_stop) < s - 1.0))
      ++next_stop;
    // Preview by the controller's lag (0.5 s), so that limits hold when the vehicle gets there.
    double vdes = vmax[std::min(metres - 1, size_t(s + 0.6 * v))];
    if (next_stop < road.stretches.size()) {
      double d = stop_position(next_stop) - s;
      vdes = std::min(vdes, std::sqrt(2 * a_brake * std::max(0.0, d - 0.2 - 0.6 * v)));
      if (d < 1.0 && v < 0.05 && wait <= 0) wait = plan_wait.uniform(1.0, 3.0);
    }
    if (wait > 0) {
      v = 0;
      wait -= dt;
      if (wait <= 0) ++next_stop;  // done: drive on
    } else {
      double a = std::clamp((vdes - v) / 0.5, -a_brake, a_acc);
      v = std::max(0.0, v + a * dt);
    }
    mo.s[i] = s;
    mo.v[i] = v;
    mo.x[i] = x;
    mo.y[i] = y;
    s += v * dt;
    heading += road.kappa(s) * v * dt;
    x += v * std::cos(heading) * dt;
    y += v * std::sin(heading) * dt;
  }
  mo.s_end = s;
  return mo;
}

void drive_suspension(const Road& road, double lateral_m, Motion& mo) {
  // Road under the tyre on the 1 cm grid, averaged over the 5 cm tyre envelope -> quarter car.
  size_t track_n = size_t((mo.s_end + 1.0) / kGridDx) + 5;
  std::vector<double> track(track_n), envelope(track_n), zr(mo.steps());
  for (size_t k = 0; k < track_n; ++k) track[k] = road.height(double(k) * kGridDx, lateral_m);
  for (size_t k = 0; k < track_n; ++k) {
    double h = 0;
    for (int j = -2; j <= 2; ++j)
      h += track[std::clamp<ptrdiff_t>(ptrdiff_t(k) + j, 0, ptrdiff_t(track_n) - 1)];
    envelope[k] = h / 5.0;
  }
  for (size_t i = 0; i < mo.steps(); ++i) {
    double g = mo.s[i] / kGridDx;
    size_t k = std::min(track_n - 2, size_t(g));
    double f = std::min(1.0, g - double(k));
    zr[i] = envelope[k] * (1 - f) + envelope[k + 1] * f;
  }
  fusion::QuarterCar car;
  mo.body_accel = fusion::quarter_car_forward(car, zr, mo.dt, &mo.body);
}

fusion::LrfGeometry down_geometry() {
  fusion::LrfGeometry g;
  g.beams = 541;
  g.first_deg = -135;
  g.step_deg = 0.5;
  g.height_m = 2.2;
  g.tilt_deg = 90;
  g.footprint_m = -0.8;
  return g;
}

fusion::LrfGeometry forward_geometry() {
  fusion::LrfGeometry g;
  g.beams = 201;
  g.first_deg = -50;
  g.step_deg = 0.5;
  g.height_m = 1.9;
  g.tilt_deg = std::atan2(1.9, 2.0) / kDeg;  // the scan line 2 m ahead of the roof mount
  g.footprint_m = 4.0;                       // roof mount at +2 m
  return g;
}

void simulate_accelerometer(const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                            fusion::DriveLog& log) {
  Rng acc_noise(seed, kAccelNoise), engine(seed, kEngine);
  const size_t steps = m.steps();
  log.accel_t.resize(steps);
  log.accel.resize(steps);
  // Engine: 4-cylinder firing frequency 2 rpm / 60 and its second harmonic, amplitude ~ rpm^2;
  // the highest of five gears (8, 14, 21, 29, 37 km/h per 1000 rpm) that keeps >= 1500 rpm.
  static const double kKmhPer1000[] = {8, 14, 21, 29, 37};
  double phase = 2.0 * std::numbers::pi * engine.uniform();
  for (size_t i = 0; i < steps; ++i) {
    log.accel_t[i] = double(i) * m.dt;
    double a = m.body_accel[i] + 0.03 * acc_noise.normal();
    if (nz.enabled) {
      double kmh = m.v[i] * 3.6, rpm = 800;
      for (int g = 4; g >= 0; --g) {
        double r = kmh / kKmhPer1000[g] * 1000.0;
        if (r >= 1500 || g == 0) {
          rpm = std::max(800.0, r);
          break;
        }
      }
      phase += 2.0 * std::numbers::pi * (2.0 * rpm / 60.0) * m.dt;
      double amp = nz.engine_accel * (rpm / 2000.0) * (rpm / 2000.0);
      a += amp * (std::sin(phase) + 0.5 * std::sin(2.0 * phase + 1.0));
      a += nz.wind_accel_per_mps * m.v[i] * engine.normal();
    }
    log.accel[i] = float(a);
  }
}

void simulate_gps(const Motion& m, uint64_t seed, fusion::DriveLog& log) {
  Rng gps(seed, kGps);
  for (double t = 0; t < log.duration_s; t += 1.0 / log.gps_hz) {
    size_t i = m.step_at(t);
    log.gps_t.push_back(t);
    log.gps_speed.push_back(float(std::max(0.0, m.v[i] + 0.1 * gps.normal())));
    log.gps_xy.push_back(float(m.x[i] + 0.5 * gps.normal()));
    log.gps_xy.push_back(float(m.y[i] + 0.5 * gps.normal()));
  }
}

// Range noise 1 mm; with nuisances, ambient sunlight on the spot a beam meets adds shot noise
// to its echo: sigma = 1 mm + down_sun_noise_m * illumination(s, l) * exp(down_sun_variation z),
// z an AR(1) process of unit variance (the sun's angle to the receiver, haze: correlation time
// down_sun_s), so the scanner is noisy in the sun where the camera sees well, and quiet in shadows
// and tunnels where the camera does not.
void simulate_lrf_down(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                       fusion::DriveLog& log) {
  Rng down(seed, kLrfDown), sun(seed, kSun);
  const fusion::LrfGeometry& gd = log.down_geo;
  const bool ambient = nz.enabled && nz.down_sun_noise_m > 0;
  const double rho = ambient ? std::exp(-1.0 / (50.0 * nz.down_sun_s)) : 0.0;
  double z = ambient ? sun.normal() : 0.0;
  for (double t = 0; t < log.duration_s; t += 1.0 / 50.0) {
    size_t i = m.step_at(t);
    double sf = m.s[i] + gd.footprint_m, hgt = gd.height_m + m.body[i];
    double sun_sigma = 0;
    if (ambient) {
      z = rho * z + std::sqrt(1 - rho * rho) * sun.normal();
      sun_sigma = nz.down_sun_noise_m * std::exp(nz.down_sun_variation * z);
    }
    log.lrf_down_t.push_back(t);
    for (int j = 0; j < gd.beams; ++j) {
      double th = (gd.first_deg + gd.step_deg * j) * kDeg;
      double r = 0;  // no return (beam above the horizon)
      if (std::fabs(th) < 89.5 * kDeg) {
        double l = hgt * std::tan(th);
        if (std::fabs(l) > 5.0) {
          r = 5.0 / std::fabs(std::sin(th));  // roadside wall / vegetation at 5 m
        } else {
          double h = road.height(sf, l);
          r = (hgt - h) / std::cos(th);
        }
        double sigma = 0.001 + (ambient ? sun_sigma * road.illumination(sf, l) : 0.0);
        r = std::round((r + sigma * down.normal()) * 1000.0) / 1000.0;
      }
      log.lrf_down.push_back(float(r));
    }
  }
}

void simulate_lrf_fwd(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                      fusion::DriveLog& log) {
  Rng fwd(seed, kLrfFwd), roof(seed, kRoof);
  const fusion::LrfGeometry& gf = log.fwd_geo;
  const double rho = nz.enabled ? std::exp(-1.0 / (75.0 * nz.roof_resonance_s)) : 0.0;
  double z = roof.normal();  // the roof's resonance state, AR(1), unit variance
  for (double t = 0; t < log.duration_s; t += 1.0 / 75.0) {
    size_t i = m.step_at(t);
    z = rho * z + std::sqrt(1 - rho * rho) * roof.normal();
    double resonance = nz.enabled ? std::exp(nz.roof_resonance * z) : 1.0;
    double alpha = gf.tilt_deg * kDeg + 0.002 * resonance * fwd.normal();
    double hgt = gf.height_m + m.body[i];
    double sigma = (0.003 + 0.004 * std::fabs(m.body_accel[i]) +
                    (nz.enabled ? nz.roof_noise_per_mps * m.v[i] : 0.0)) *
                   resonance;
    log.lrf_fwd_t.push_back(t);
    for (int j = 0; j < gf.beams; ++j) {
      double ph = (gf.first_deg + gf.step_deg * j) * kDeg;
      double tr = hgt / (std::cos(ph) * std::sin(alpha));  // flat-ground range
      double l = tr * std::sin(ph), ahead = hgt / std::tan(alpha);
      double h = road.height(m.s[i] + gf.footprint_m - 2.0 + ahead, l);
      double r = (hgt - h) / (std::cos(ph) * std::sin(alpha));
      r = std::round((r + sigma * fwd.normal()) * 1000.0) / 1000.0;
      log.lrf_fwd.push_back(float(r));
    }
  }
}

// Auto-exposure: the exposure E (1 in full sun) follows 1 / (mean illumination of the frame)
// with a first-order lag; exposure time t = clamp(E t_sun, t_sun, t_max), the rest is analogue
// gain G = E t_sun / t (which amplifies the noise). Motion blur: the road moves v t during the
// exposure, a box average over 1 cm rows. Noise sigma = G sqrt(9 + 0.21 signal / G) grey levels
// (6 at mid grey in sun). Saturates at 0 and 255.
void simulate_camera(const Road& road, const Motion& m, const NuisanceConfig& nz, uint64_t seed,
                     fusion::DriveLog& log) {
  Rng cam(seed, kCamera);
  const int W = log.camera_width, H = log.camera_height;
  const double pix = log.camera_pixel_m, t_sun = nz.exposure_sun_ms * 1e-3,
               t_max = nz.exposure_max_ms * 1e-3;
  const double lag = nz.enabled ? 1.0 - std::exp(-1.0 / (30.0 * nz.exposure_tau_s)) : 1.0;
  double E = -1;
  std::vector<double> rows;
  for (double t = 0; t < log.duration_s; t += 1.0 / 30.0) {
    size_t i = m.step_at(t);
    double sc = m.s[i] + log.camera_footprint_m;
    // Metering: the mean grey of a 4 x 4 grid over the frame at E = 1 (albedo x illumination).
    double metered = 0;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) {
        double sp = sc + (1.5 - a) * H * pix / 4, lp = (1.5 - b) * W * pix / 4;
        metered +=
            camera_texture(road, road.stretch_index(sp), sp, lp) * road.illumination(sp, lp) / 16.0;
      }
    double target = nz.enabled ? 128.0 / std::max(metered, 2.0) : 1.0;
    E = E < 0 ? target : E + (target - E) * lag;
    double t_exp = std::clamp(E * t_sun, t_sun, std::max(t_sun, t_max)),
           gain = std::max(1.0, E * t_sun / t_exp);
    double flicker = cam.uniform(0.97, 1.03);
    int nb = std::clamp(int(std::lround(m.v[i] * t_exp / pix)), 1, 32);
    rows.assign(size_t(H + nb - 1) * W, 0.0);
    for (int r = 0; r < H + nb - 1; ++r)
      for (int c = 0; c < W; ++c) {
        double sp = sc + (H / 2.0 - r - 0.5) * pix, lp = (W / 2.0 - c - 0.5) * pix;
        rows[size_t(r) * W + c] =
            camera_texture(road, road.stretch_index(sp), sp, lp) * road.illumination(sp, lp);
      }
    log.camera_t.push_back(t);
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c) {
        double g = 0;
        for (int b = 0; b < nb; ++b) g += rows[size_t(r + b) * W + c];
        g = g / nb * E * flicker;
        g += gain * std::sqrt(9.0 + 0.21 * std::max(0.0, g) / gain) * cam.normal();
        log.camera.push_back(uint8_t(std::clamp(std::lround(g), 0L, 255L)));
      }
  }
}

void record_truth(const Road& road, const Motion& m, fusion::DriveLog& log) {
  for (size_t i = 0; i < m.steps(); i += 10) {
    log.truth_t.push_back(double(i) * m.dt);
    log.truth_s.push_back(m.s[i]);
    log.truth_terrain.push_back(fusion::terrain_at(road.stretches, m.s[i]));
  }
}

}  // namespace vkt::sim::drive
