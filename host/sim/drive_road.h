// SPDX-License-Identifier: Apache-2.0
// The drive simulator's road (host/sim/drive_sim.h describes it): stretches of one terrain each,
// their ISO 8608 longitudinal profile, texture waves, concrete joints, turns, and the nuisance
// fields in road coordinates (tunnels, shadows, wet spots, wheel-track defects) that the
// sensor functions (drive_sensors.h) sample.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "host/common/units.h"
#include "host/fusion/drive_log.h"
#include "host/sim/drive_random.h"
#include "host/sim/drive_sim.h"

namespace vkt::sim::drive {

using fusion::kAsphalt;
using fusion::kConcrete;
using fusion::kGrass;
using fusion::kGravel;
using fusion::kPatchLength;
using fusion::kTerrainCount;
using fusion::Stretch;

constexpr double kGridDx = 0.01;  // road profile grid, m

// A sum of plane waves: texture of one stretch.
struct Waves {
  static constexpr int kCount = 64;
  std::array<double, kCount> amp{}, ks{}, kl{}, phase{};
  double eval(double s, double l) const {
    double h = 0;
    for (int k = 0; k < kCount; ++k)
      h += amp[k] * std::cos(2.0 * std::numbers::pi * (ks[k] * s + kl[k] * l) + phase[k]);
    return h;
  }
};

struct Turn {
  double start, end, kappa;
};

struct Defect {
  double start, length, height;  // raised cosine over [start, start + length), m
};
inline double smoothstep(double lo, double hi, double x) {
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
        h += it->height * 0.5 *
             (1 - std::cos(2.0 * std::numbers::pi * (s - it->start) / it->length));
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

// The road of one seed, long enough for max_length metres of driving. balanced: the stretches'
// terrains in a shuffled cycle (each 4 consecutive stretches hold every terrain once); false:
// a random order of the four, then independent draws (no terrain twice in a row).
Road plan_road(uint64_t seed, double max_length, const NuisanceConfig& nz, bool balanced = true);

// Camera grey value of the road at (s, l) of stretch k before exposure, gain and noise.
float camera_texture(const Road& road, size_t k, double s, double l);

}  // namespace vkt::sim::drive
