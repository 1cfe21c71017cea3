// SPDX-License-Identifier: Apache-2.0
#include "host/sim/drive_road.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "host/fusion/road_models.h"

namespace vkt::sim::drive {
namespace {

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

Waves make_waves(const TerrainSpec& spec, double rms, Rng& rng) {
  Waves w;
  double total = 0;
  for (int k = 0; k < Waves::kCount; ++k) {
    double n = spec.band_lo * std::pow(spec.band_hi / spec.band_lo, rng.uniform());
    double dir = std::numbers::pi * rng.uniform();
    w.ks[k] = n * std::cos(dir);
    w.kl[k] = n * std::sin(dir);
    w.phase[k] = 2.0 * std::numbers::pi * rng.uniform();
    w.amp[k] = std::pow(n, -0.25);  // PSD ~ n^-1.5 with log-uniform frequencies: a^2 ~ n^-0.5
    total += 0.5 * w.amp[k] * w.amp[k];
  }
  for (double& a : w.amp) a *= rms / std::sqrt(total);
  return w;
}

}  // namespace

Road plan_road(uint64_t seed, double max_length, const NuisanceConfig& nz, bool balanced) {
  Road road;
  road.nz = nz;
  road.salt = uint32_t(splitmix64(seed ^ kSalt) >> 40);
  Rng plan(seed, kPlan), wave_rng(seed, kWaves);
  // The terrains in a shuffled cycle: every 4 consecutive stretches from the start (0-3, 4-7,
  // ...) hold each terrain once, in a fresh random order, never the previous stretch's terrain
  // twice in a row; so a drive of n stretches has floor(n / 4) or more of every terrain. (Until
  // session 7 the terrains after the first four were independent draws: at 4 minutes some
  // seeds had a terrain on 2-3 short stretches, 9 training patches.)
  std::array<int, 4> order{0, 1, 2, 3};
  double s = 0;
  int prev = -1;
  for (size_t k = 0; s < max_length; ++k) {
    int terrain;
    if (balanced) {
      if (k % 4 == 0) {
        for (int i = 3; i > 0; --i) std::swap(order[i], order[plan.integer(0, i)]);
        if (order[0] == prev) std::swap(order[0], order[plan.integer(1, 3)]);
      }
      terrain = order[k % 4];
    } else {
      if (k == 0)
        for (int i = 3; i > 0; --i) std::swap(order[i], order[plan.integer(0, i)]);
      terrain = k < 4 ? order[k] : plan.integer(0, 3);
      if (k >= 4 && terrain == prev) terrain = (terrain + 1 + plan.integer(0, 2)) % 4;
    }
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
  road.profile = fusion::iso8608_profile(n, kGridDx, 1.0, 0.02, prof.engine());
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

}  // namespace vkt::sim::drive
