// SPDX-License-Identifier: Apache-2.0
// The drive simulator's random numbers and noise fields: one RNG per (seed, stream), so each
// sensor draws from its own stream and adding a draw to one sensor leaves the others' drives
// unchanged; lattice hashes for noise fields fixed in road coordinates (value noise, Worley).
// Independent of the standard library's distributions: the same seed gives the same bytes on
// every platform.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "host/common/random.h"

namespace vkt::sim::drive {

using vkt::splitmix64;  // host/common/random.h

// One stream per (seed, stream): std::mt19937_64 (its sequence is fixed by the standard)
// seeded through splitmix64, with host/common/random.h's uniforms and Box-Muller.
struct Rng : Random<Mt19937_64> {
  Rng(uint64_t seed, uint64_t stream)
      : Random(splitmix64(seed * 0x100000001B3ull + splitmix64(stream))) {}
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
  kJoints,
  kSun
};

// Integer lattice hash -> [0, 1).
inline float hash01(int64_t x, int64_t y, uint32_t salt) {
  uint64_t h =
      splitmix64(uint64_t(x) * 0x9E3779B1ull ^ splitmix64(uint64_t(y) + (uint64_t(salt) << 32)));
  return float(h >> 40) * 0x1.0p-24f;
}
inline float value_noise(double x, double y, uint32_t salt) {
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
inline void worley(double x, double y, uint32_t salt, float& f1, float& f2, float& id) {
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

}  // namespace vkt::sim::drive
