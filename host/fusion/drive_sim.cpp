#include "host/fusion/drive_sim.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "host/fusion/road_models.h"
#include "host/io/image.h"
#include "host/io/npy.h"

namespace vkt::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kGridDx = 0.01;  // road profile grid, m

// ---- deterministic random numbers (independent of the standard library's distributions) ----
uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}
struct Rng {
  std::mt19937_64 g;
  Rng(uint64_t seed, uint64_t stream)
      : g(splitmix64(seed * 0x100000001B3ull + splitmix64(stream))) {}
  double uniform() { return double(g() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  int integer(int lo, int hi) { return lo + int(uniform() * double(hi - lo + 1)); }  // [lo, hi]
  double normal() {
    double u1 = std::max(uniform(), 1e-300), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
  }
};
enum Stream : uint64_t {
  kPlan = 1,
  kTurns,
  kProfile,
  kWaves,
  kAccelNoise,
  kGps,
  kLrfDown,
  kLrfFwd,
  kCamera,
  kTunnels,
  kDefects,
  kEngine,
  kRoof,
  kSalt,
  kJoints
};

// Integer lattice hash -> [0, 1).
float hash01(int64_t x, int64_t y, uint32_t salt) {
  uint64_t h =
      splitmix64(uint64_t(x) * 0x9E3779B1ull ^ splitmix64(uint64_t(y) + (uint64_t(salt) << 32)));
  return float(h >> 40) * 0x1.0p-24f;
}
float value_noise(double x, double y, uint32_t salt) {
  double fx = std::floor(x), fy = std::floor(y);
  int64_t ix = int64_t(fx), iy = int64_t(fy);
  float tx = float(x - fx), ty = float(y - fy);
  tx = tx * tx * (3 - 2 * tx);
  ty = ty * ty * (3 - 2 * ty);
  float a = hash01(ix, iy, salt), b = hash01(ix + 1, iy, salt);
  float c = hash01(ix, iy + 1, salt), d = hash01(ix + 1, iy + 1, salt);
  return (a + (b - a) * tx) + ((c + (d - c) * tx) - (a + (b - a) * tx)) * ty;
}
// Distance to the nearest and second-nearest jittered lattice point (Worley), and the nearest's id.
void worley(double x, double y, uint32_t salt, float& f1, float& f2, float& id) {
  int64_t ix = int64_t(std::floor(x)), iy = int64_t(std::floor(y));
  f1 = f2 = 1e9f;
  id = 0;
  for (int64_t j = iy - 1; j <= iy + 1; ++j)
    for (int64_t i = ix - 1; i <= ix + 1; ++i) {
      uint64_t h = splitmix64(uint64_t(i) * 0x9E3779B1ull ^
                              splitmix64(uint64_t(j) + (uint64_t(salt) << 32)));
      float px = float(h >> 40) * 0x1.0p-24f, py = float((h >> 16) & 0xffffff) * 0x1.0p-24f;
      float dx = float(x - double(i)) - px, dy = float(y - double(j)) - py;
      float d = std::sqrt(dx * dx + dy * dy);
      if (d < f1) {
        f2 = f1;
        f1 = d;
        id = float(h & 0xffff) * 0x1.0p-16f;
      } else if (d < f2) {
        f2 = d;
      }
    }
}

// ---- terrain parameters (001 Sec. 4.2 speeds; classes and textures are our choice) ----------
struct TerrainSpec {
  double gd_n0;             // nominal ISO 8608 Gd(n0)
  double texture_rms;       // nominal texture RMS, m
  double spread;            // per-stretch factor drawn in [1/spread, spread] (log-uniform)
  double band_lo, band_hi;  // texture band, cycles/m
  double kmh_lo, kmh_hi;
};
constexpr std::array<TerrainSpec, kTerrainCount> kSpecs{{
    {16e-6, 1.5e-3, 1.3, 3.0, 60.0, 20, 70},    // asphalt: class A, chip macrotexture
    {32e-6, 0.7e-3, 1.3, 2.0, 40.0, 20, 40},    // concrete: class A/B, smooth, joints
    {256e-6, 6.0e-3, 1.25, 1.0, 30.0, 20, 30},  // grass: class C, tufts
    {512e-6, 4.0e-3, 1.25, 4.0, 60.0, 18, 22},  // gravel: class C/D, stones
}};

// A sum of plane waves: texture of one stretch.
struct Waves {
  static constexpr int kCount = 64;
  std::array<double, kCount> amp{}, ks{}, kl{}, phase{};
  double eval(double s, double l) const {
    double h = 0;
    for (int k = 0; k < kCount; ++k)
      h += amp[k] * std::cos(2.0 * kPi * (ks[k] * s + kl[k] * l) + phase[k]);
    return h;
  }
};
Waves make_waves(const TerrainSpec& spec, double rms, Rng& rng) {
  Waves w;
  double total = 0;
  for (int k = 0; k < Waves::kCount; ++k) {
    double n = spec.band_lo * std::pow(spec.band_hi / spec.band_lo, rng.uniform());
    double dir = kPi * rng.uniform();
    w.ks[k] = n * std::cos(dir);
    w.kl[k] = n * std::sin(dir);
    w.phase[k] = 2.0 * kPi * rng.uniform();
    w.amp[k] = std::pow(n, -0.25);  // PSD ~ n^-1.5 with log-uniform frequencies: a^2 ~ n^-0.5
    total += 0.5 * w.amp[k] * w.amp[k];
  }
  for (double& a : w.amp) a *= rms / std::sqrt(total);
  return w;
}

struct Turn {
  double start, end, kappa;
};

struct Defect {
  double start, length, height;  // raised cosine over [start, start + length), m
};
double smoothstep(double lo, double hi, double x) {
  double t = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

struct Road {
  NuisanceConfig nz;
  uint32_t salt = 0;                           // per seed, for the nuisance fields
  std::vector<std::array<double, 2>> tunnels;  // [start, end) of path length
  std::vector<Defect> defects;                 // in the left wheel track, sorted by start
  std::vector<Stretch> stretches;
  std::vector<Waves> waves;                  // per stretch
  std::vector<double> brightness, contrast;  // camera look per stretch
  std::vector<double> profile;               // ISO profile + joints on the 1 cm grid
  std::vector<double> joints;                // transverse joints of the concrete slabs, sorted
  bool on_joint(double s, double width) const {
    auto it = std::upper_bound(joints.begin(), joints.end(), s);
    return it != joints.begin() && s - *(it - 1) < width;
  }
  std::vector<Turn> turns;

  size_t stretch_index(double s) const {
    auto it = std::upper_bound(stretches.begin(), stretches.end(), s,
                               [](double v, const Stretch& st) { return v < st.end_m; });
    return size_t(std::min<ptrdiff_t>(it - stretches.begin(), ptrdiff_t(stretches.size()) - 1));
  }
  double longitudinal(double s) const {
    double g = std::clamp(s / kGridDx, 0.0, double(profile.size() - 2));
    size_t i = size_t(g);
    double f = g - double(i);
    return profile[i] * (1 - f) + profile[i + 1] * f;
  }
  // Texture amplitude factor: wear and repairs vary along and across the road.
  double texture_factor(double s, double l) const {
    if (!nz.enabled || nz.texture_variation <= 0) return 1.0;
    return std::exp(nz.texture_variation * (2.0 * value_noise(s / 5.0, l / 0.7, salt + 11) - 1.0));
  }
  // Wheel-track defects: the 14 cm wide band of the left tyre (l in [0.63, 0.77]).
  double defect_height(double s, double l) const {
    if (defects.empty() || l < 0.63 || l > 0.77) return 0.0;
    auto it = std::upper_bound(defects.begin(), defects.end(), s,
                               [](double v, const Defect& d) { return v < d.start; });
    double h = 0;
    for (int back = 0; back < 3 && it != defects.begin(); ++back) {
      --it;
      if (s < it->start + it->length)
        h += it->height * 0.5 * (1 - std::cos(2.0 * kPi * (s - it->start) / it->length));
    }
    return h;
  }
  // Height of the surface; the texture only within `texture_half_width` of the centre line.
  double height(double s, double l, double texture_half_width = 1.0) const {
    double h = longitudinal(s) + defect_height(s, l);
    if (std::fabs(l) <= texture_half_width)
      h += texture_factor(s, l) * waves[stretch_index(s)].eval(s, l);
    return h;
  }
  // Camera illumination (sun = 1): tunnels, tree shadows in shaded 20 m sections.
  double illumination(double s, double l) const {
    if (!nz.enabled) return 1.0;
    for (const auto& t : tunnels) {
      if (s >= t[0] - 0.5 && s < t[1] + 0.5) {  // 0.5 m dusk at each portal
        double w = std::min(smoothstep(t[0] - 0.5, t[0] + 0.5, s),
                            1.0 - smoothstep(t[1] - 0.5, t[1] + 0.5, s));
        return 1.0 - (1.0 - nz.tunnel_light) * w;
      }
    }
    int64_t section = int64_t(std::floor(s / 20.0));
    if (hash01(section, 0, salt + 13) >= nz.shade_cover) return 1.0;
    double shade =
        smoothstep(0.46, 0.54, value_noise(s / 1.5, l / 1.5, salt + 17));  // soft-edged crowns
    return 1.0 - (1.0 - nz.shade_light) * shade;
  }
  // Wet (darker, flatter) or dirty (lighter, flatter) spots in a wet_cover fraction of 3 m cells.
  double wet_grey(double s, double l, double g) const {
    if (!nz.enabled || nz.wet_cover <= 0) return g;
    int64_t cell = int64_t(std::floor(s / 3.0));
    float h = hash01(cell, 1, salt + 19);
    if (h >= nz.wet_cover) return g;
    double w = smoothstep(0.35, 0.5, value_noise(s / 0.8, l / 0.8, salt + 23));
    bool wet = h < 0.5 * nz.wet_cover;
    double flat = 128 + (wet ? 0.5 : 0.6) * (g - 128) + (wet ? -30.0 : 25.0);
    return g + w * (flat - g);
  }
  double kappa(double s) const {
    for (const Turn& t : turns)
      if (s >= t.start && s < t.end) return t.kappa;
    return 0;
  }
};

Road plan_road(uint64_t seed, double max_length, const NuisanceConfig& nz) {
  Road road;
  road.nz = nz;
  road.salt = uint32_t(splitmix64(seed ^ kSalt) >> 40);
  Rng plan(seed, kPlan), wave_rng(seed, kWaves);
  std::array<int, 4> order{0, 1, 2, 3};
  for (int i = 3; i > 0; --i) std::swap(order[i], order[plan.integer(0, i)]);
  double s = 0;
  int prev = -1;
  for (size_t k = 0; s < max_length; ++k) {
    int terrain = k < 4 ? order[k] : plan.integer(0, 3);
    if (k >= 4 && terrain == prev) terrain = (terrain + 1 + plan.integer(0, 2)) % 4;
    const TerrainSpec& spec = kSpecs[terrain];
    Stretch st;
    st.start_m = s;
    st.end_m = s + kPatchLength * plan.integer(10, 30);
    st.terrain = terrain;
    st.gd_n0 = spec.gd_n0 * std::pow(2.0, plan.uniform(-0.5, 0.5));
    st.texture_rms = spec.texture_rms * std::pow(spec.spread, plan.uniform(-1, 1));
    st.target_kmh = plan.uniform(spec.kmh_lo, spec.kmh_hi);
    if (plan.uniform() < 0.3)
      st.stop_at_m = st.start_m + plan.uniform(0.3, 0.7) * (st.end_m - st.start_m);
    road.stretches.push_back(st);
    road.waves.push_back(make_waves(spec, st.texture_rms, wave_rng));
    road.brightness.push_back(plan.uniform(-20, 20));
    road.contrast.push_back(plan.uniform(0.85, 1.15));
    prev = terrain;
    s = st.end_m;
  }
  // Turns: straights of 30-150 m between arcs of 15-50 m with radius 20-80 m.
  Rng turns(seed, kTurns);
  for (double p = turns.uniform(30, 150); p < s;) {
    double len = turns.uniform(15, 50), radius = turns.uniform(20, 80);
    road.turns.push_back({p, p + len, (turns.uniform() < 0.5 ? -1.0 : 1.0) / radius});
    p += len + turns.uniform(30, 150);
  }
  if (nz.enabled) {
    // Underpasses / tunnels on asphalt (001 Sec. 4.2: the asphalt data include tunnels), 10-40 m.
    Rng tun(seed, kTunnels);
    for (const Stretch& st : road.stretches) {
      if (st.terrain != kAsphalt || tun.uniform() >= nz.tunnel_probability) continue;
      double len = std::min(tun.uniform(10, 40), 0.8 * (st.end_m - st.start_m));
      double a = st.start_m + tun.uniform(0.1, 0.9) * (st.end_m - st.start_m - len);
      road.tunnels.push_back({a, a + len});
    }
    // Wheel-track defects: a Poisson process, 0.2-1.2 m long, height N(0, depth).
    Rng def(seed, kDefects);
    double rate = nz.defects_per_100m / 100.0;
    for (double p = rate > 0 ? -std::log(std::max(def.uniform(), 1e-12)) / rate : s; p < s;
         p += -std::log(std::max(def.uniform(), 1e-12)) / rate)
      road.defects.push_back({p, def.uniform(0.2, 1.2), nz.defect_depth_m * def.normal()});
  }
  // Longitudinal profile: one unit ISO 8608 profile scaled by sqrt(Gd(n0)) per stretch (blended
  // over 1 m at boundaries), plus concrete joints.
  // Jointed plain concrete: slabs of 4-6 m (random spacing), each faulted (its approach end
  // lower than the previous slab's leave end by f ~ N(2.5, 1) mm, >= 0, rising over the slab:
  // a sawtooth) and curled (edges up by c ~ U(0.5, 1.5) mm, parabolic); a sealed 1 cm gap 4 mm
  // deep at each joint. The tyre envelope and the quarter car turn these into the periodic
  // "thump" a driver feels on concrete.
  Rng jr(seed, kJoints);
  struct Slab {
    double start, end, fault, curl;
  };
  std::vector<Slab> slabs;
  for (const Stretch& st : road.stretches) {
    if (st.terrain != kConcrete) continue;
    for (double a = st.start_m + jr.uniform(0, 4); a < st.end_m;) {
      double len = jr.uniform(4.0, 6.0), b = std::min(a + len, st.end_m);
      slabs.push_back(
          {a, b, std::max(0.0, 2.5e-3 + 1e-3 * jr.normal()), jr.uniform(0.5e-3, 1.5e-3)});
      if (a > st.start_m) road.joints.push_back(a);
      a += len;
    }
  }
  Rng prof(seed, kProfile);
  size_t n = size_t(s / kGridDx) + 2;
  road.profile = iso8608_profile(n, kGridDx, 1.0, 0.02, prof.g);
  for (size_t i = 0; i < n; ++i) {
    double x = double(i) * kGridDx;
    size_t k = road.stretch_index(x);
    double g = std::sqrt(road.stretches[k].gd_n0);
    double to_end = road.stretches[k].end_m - x;
    if (to_end < 0.5 && k + 1 < road.stretches.size()) {
      double w = 0.5 - to_end;  // 0 .. 0.5 over the last half metre
      g = g * (1 - w) + std::sqrt(road.stretches[k + 1].gd_n0) * w;
    } else if (x - road.stretches[k].start_m < 0.5 && k > 0) {
      double w = 0.5 - (x - road.stretches[k].start_m);
      g = g * (1 - w) + std::sqrt(road.stretches[k - 1].gd_n0) * w;
    }
    road.profile[i] *= g;
  }
  for (const Slab& sl : slabs) {
    size_t i0 = size_t(std::ceil(sl.start / kGridDx)),
           i1 = std::min(n, size_t(std::ceil(sl.end / kGridDx)));
    double len = sl.end - sl.start;
    for (size_t i = i0; i < i1; ++i) {
      double u = (double(i) * kGridDx - sl.start) / len, c = 2 * u - 1;
      road.profile[i] += sl.fault * (u - 0.5) + sl.curl * (c * c - 1.0 / 3.0);
      if (double(i) * kGridDx - sl.start < 0.01 && road.on_joint(double(i) * kGridDx, 0.01))
        road.profile[i] -= 0.004;
    }
  }
  return road;
}

// Camera grey value of the road at (s, l) before exposure, gain and noise.
float camera_texture(const Road& road, size_t k, double s, double l) {
  const Stretch& st = road.stretches[k];
  uint32_t salt = uint32_t(k * 31 + 5);
  float g = 0;
  switch (st.terrain) {
    case kAsphalt: {
      g = 110 + 60 * (value_noise(s / 0.012, l / 0.012, salt) - 0.5f) +
          20 * (value_noise(s / 0.06, l / 0.06, salt + 1) - 0.5f);
      if (hash01(int64_t(std::floor(s / 0.015)), int64_t(std::floor(l / 0.015)), salt + 2) > 0.93f)
        g += 45;
      break;
    }
    case kConcrete: {
      g = 140 + 24 * (value_noise(s / 0.08, l / 0.08, salt) - 0.5f) +
          40 * (value_noise(s / 0.015, l / 0.015, salt + 1) - 0.5f);
      if (hash01(int64_t(std::floor(s / 0.01)), int64_t(std::floor(l / 0.01)), salt + 2) > 0.97f)
        g -= 40;
      if (road.on_joint(s, 0.012)) g -= 70;  // sealed joint
      break;
    }
    case kGrass: {
      double a = 0.5 * std::sin(s * 7.0) + 0.3;  // blades lean with the mowing direction
      double u = s * std::cos(a) + l * std::sin(a), v = -s * std::sin(a) + l * std::cos(a);
      g = 95 + 140 * (value_noise(u / 0.05, v / 0.007, salt) - 0.5f) +
          50 * (value_noise(s / 0.2, l / 0.2, salt + 1) - 0.5f);
      break;
    }
    default: {  // gravel: stones of ~2.5 cm with dark gaps
      float f1, f2, id;
      worley(s / 0.025, l / 0.025, salt, f1, f2, id);
      g = 70 + 130 * id - std::max(0.0f, 60 * (0.25f - (f2 - f1)) * 4);
      g += 15 * (value_noise(s / 0.005, l / 0.005, salt + 3) - 0.5f);
      break;
    }
  }
  return float(road.wet_grey(s, l, road.brightness[k] + road.contrast[k] * (g - 128) + 128));
}

LrfGeometry down_geometry() {
  LrfGeometry g;
  g.beams = 541;
  g.first_deg = -135;
  g.step_deg = 0.5;
  g.height_m = 2.2;
  g.tilt_deg = 90;
  g.footprint_m = -0.8;
  return g;
}
LrfGeometry forward_geometry() {
  LrfGeometry g;
  g.beams = 201;
  g.first_deg = -50;
  g.step_deg = 0.5;
  g.height_m = 1.9;
  g.tilt_deg = std::atan2(1.9, 2.0) / kDeg;  // the scan line 2 m ahead of the roof mount
  g.footprint_m = 4.0;                       // roof mount at +2 m
  return g;
}

}  // namespace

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

const char* terrain_name(int terrain) {
  static const char* names[] = {"asphalt", "concrete", "grass", "gravel"};
  return terrain >= 0 && terrain < kTerrainCount ? names[terrain] : "unknown";
}

int32_t terrain_at(const std::vector<Stretch>& stretches, double s) {
  auto it = std::upper_bound(stretches.begin(), stretches.end(), s,
                             [](double v, const Stretch& st) { return v < st.end_m; });
  if (it == stretches.end() || s < it->start_m) return -1;
  return it->terrain;
}

DriveLog simulate_drive(const DriveSimConfig& config) {
  if (!(config.minutes > 0) || config.minutes > 120)
    throw std::invalid_argument("simulate drive: --minutes must be in (0, 120]");
  DriveLog log;
  log.seed = config.seed;
  log.duration_s = config.minutes * 60.0;
  log.down_geo = down_geometry();
  log.fwd_geo = forward_geometry();
  const NuisanceConfig& nz = config.nuisance;
  Road road = plan_road(config.seed, log.duration_s * 20.0 + 200.0, nz);
  log.stretches = road.stretches;
  log.nuisances = to_json(nz);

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

  // Drive at 1 kHz (the accelerometer's rate).
  const double dt = 1.0 / log.accel_hz;
  size_t steps = size_t(log.duration_s * log.accel_hz);
  std::vector<double> s_at(steps), v_at(steps), x_at(steps), y_at(steps), zr(steps);
  double s = 0, v = 0, heading = 0, x = 0, y = 0, wait = 0;
  size_t next_stop = 0;
  auto stop_position = [&](size_t k) { return road.stretches[k].stop_at_m; };
  Rng plan_wait(config.seed, kPlan + 100);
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
    s_at[i] = s;
    v_at[i] = v;
    x_at[i] = x;
    y_at[i] = y;
    s += v * dt;
    heading += road.kappa(s) * v * dt;
    x += v * std::cos(heading) * dt;
    y += v * std::sin(heading) * dt;
  }

  // Road under the tyre on the 1 cm grid, averaged over the 5 cm tyre envelope -> quarter car.
  size_t track_n = size_t((s + 1.0) / kGridDx) + 5;
  std::vector<double> track(track_n), envelope(track_n);
  for (size_t k = 0; k < track_n; ++k)
    track[k] = road.height(double(k) * kGridDx, log.accel_lateral_m);
  for (size_t k = 0; k < track_n; ++k) {
    double h = 0;
    for (int j = -2; j <= 2; ++j)
      h += track[std::clamp<ptrdiff_t>(ptrdiff_t(k) + j, 0, ptrdiff_t(track_n) - 1)];
    envelope[k] = h / 5.0;
  }
  for (size_t i = 0; i < steps; ++i) {
    double g = s_at[i] / kGridDx;
    size_t k = std::min(track_n - 2, size_t(g));
    double f = std::min(1.0, g - double(k));
    zr[i] = envelope[k] * (1 - f) + envelope[k + 1] * f;
  }
  QuarterCar car;
  std::vector<double> body;
  std::vector<double> acc = quarter_car_forward(car, zr, dt, &body);
  Rng acc_noise(config.seed, kAccelNoise), engine(config.seed, kEngine);
  log.accel_t.resize(steps);
  log.accel.resize(steps);
  // Engine: 4-cylinder firing frequency 2 rpm / 60 and its second harmonic, amplitude ~ rpm^2;
  // the highest of five gears (8, 14, 21, 29, 37 km/h per 1000 rpm) that keeps >= 1500 rpm.
  static const double kKmhPer1000[] = {8, 14, 21, 29, 37};
  double phase = 2.0 * kPi * engine.uniform();
  for (size_t i = 0; i < steps; ++i) {
    log.accel_t[i] = double(i) * dt;
    double a = acc[i] + 0.03 * acc_noise.normal();
    if (nz.enabled) {
      double kmh = v_at[i] * 3.6, rpm = 800;
      for (int g = 4; g >= 0; --g) {
        double r = kmh / kKmhPer1000[g] * 1000.0;
        if (r >= 1500 || g == 0) {
          rpm = std::max(800.0, r);
          break;
        }
      }
      phase += 2.0 * kPi * (2.0 * rpm / 60.0) * dt;
      double amp = nz.engine_accel * (rpm / 2000.0) * (rpm / 2000.0);
      a += amp * (std::sin(phase) + 0.5 * std::sin(2.0 * phase + 1.0));
      a += nz.wind_accel_per_mps * v_at[i] * engine.normal();
    }
    log.accel[i] = float(a);
  }
  auto step_at = [&](double t) { return std::min(steps - 1, size_t(std::llround(t / dt))); };

  // GPS, 10 Hz.
  Rng gps(config.seed, kGps);
  for (double t = 0; t < log.duration_s; t += 1.0 / log.gps_hz) {
    size_t i = step_at(t);
    log.gps_t.push_back(t);
    log.gps_speed.push_back(float(std::max(0.0, v_at[i] + 0.1 * gps.normal())));
    log.gps_xy.push_back(float(x_at[i] + 0.5 * gps.normal()));
    log.gps_xy.push_back(float(y_at[i] + 0.5 * gps.normal()));
  }

  // Downward laser scanner.
  Rng down(config.seed, kLrfDown);
  const LrfGeometry& gd = log.down_geo;
  for (double t = 0; t < log.duration_s; t += 1.0 / 50.0) {
    size_t i = step_at(t);
    double sf = s_at[i] + gd.footprint_m, hgt = gd.height_m + body[i];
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
        r = std::round((r + 0.001 * down.normal()) * 1000.0) / 1000.0;
      }
      log.lrf_down.push_back(float(r));
    }
  }

  // Forward-looking laser scanner on the roof.
  Rng fwd(config.seed, kLrfFwd), roof(config.seed, kRoof);
  const LrfGeometry& gf = log.fwd_geo;
  const double rho = nz.enabled ? std::exp(-1.0 / (75.0 * nz.roof_resonance_s)) : 0.0;
  double z = roof.normal();  // the roof's resonance state, AR(1), unit variance
  for (double t = 0; t < log.duration_s; t += 1.0 / 75.0) {
    size_t i = step_at(t);
    z = rho * z + std::sqrt(1 - rho * rho) * roof.normal();
    double resonance = nz.enabled ? std::exp(nz.roof_resonance * z) : 1.0;
    double alpha = gf.tilt_deg * kDeg + 0.002 * resonance * fwd.normal();
    double hgt = gf.height_m + body[i];
    double sigma =
        (0.003 + 0.004 * std::fabs(acc[i]) + (nz.enabled ? nz.roof_noise_per_mps * v_at[i] : 0.0)) *
        resonance;
    log.lrf_fwd_t.push_back(t);
    for (int j = 0; j < gf.beams; ++j) {
      double ph = (gf.first_deg + gf.step_deg * j) * kDeg;
      double tr = hgt / (std::cos(ph) * std::sin(alpha));  // flat-ground range
      double l = tr * std::sin(ph), ahead = hgt / std::tan(alpha);
      double h = road.height(s_at[i] + gf.footprint_m - 2.0 + ahead, l);
      double r = (hgt - h) / (std::cos(ph) * std::sin(alpha));
      r = std::round((r + sigma * fwd.normal()) * 1000.0) / 1000.0;
      log.lrf_fwd.push_back(float(r));
    }
  }

  // Downward camera.
  // Auto-exposure: the exposure E (1 in full sun) follows 1 / (mean illumination of the frame)
  // with a first-order lag; exposure time t = clamp(E t_sun, t_sun, t_max), the rest is analogue
  // gain G = E t_sun / t (which amplifies the noise). Motion blur: the road moves v t during the
  // exposure, a box average over 1 cm rows. Noise sigma = G sqrt(9 + 0.21 signal / G) grey levels
  // (6 at mid grey in sun). Saturates at 0 and 255.
  Rng cam(config.seed, kCamera);
  const int W = log.camera_width, H = log.camera_height;
  const double pix = log.camera_pixel_m, t_sun = nz.exposure_sun_ms * 1e-3,
               t_max = nz.exposure_max_ms * 1e-3;
  const double lag = nz.enabled ? 1.0 - std::exp(-1.0 / (30.0 * nz.exposure_tau_s)) : 1.0;
  double E = -1;
  std::vector<double> rows;
  for (double t = 0; t < log.duration_s; t += 1.0 / 30.0) {
    size_t i = step_at(t);
    double sc = s_at[i] + log.camera_footprint_m;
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
    int nb = std::clamp(int(std::lround(v_at[i] * t_exp / pix)), 1, 32);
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

  // Only the stretches the drive reached.
  while (log.stretches.size() > 4 && log.stretches.back().start_m > s) log.stretches.pop_back();

  // Ground truth at 100 Hz.
  for (size_t i = 0; i < steps; i += 10) {
    log.truth_t.push_back(double(i) * dt);
    log.truth_s.push_back(s_at[i]);
    log.truth_terrain.push_back(terrain_at(road.stretches, s_at[i]));
  }
  return log;
}

}  // namespace vkt::fusion
