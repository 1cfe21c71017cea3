// SPDX-License-Identifier: Apache-2.0
// Seeded random numbers for the simulators and the SVM folds: our own engines and
// distributions, so that a seed gives the same bytes on every platform and standard library
// (std's distributions differ between libraries). One distribution layer, Random<Engine, Real>,
// over three engines, each the one a simulator has used since its first version (changing it
// would change every simulated scene, and so every figure measured on them):
//   SplitMix64    host/sim/scan_sim.cpp (Real = float), host/spectral/iso8608.cpp, selfcheck
//   Xoshiro256ss  host/sim/striper_sim.cpp
//   Mt19937_64    host/sim/drive_random.h (the drive simulator)
// and, for the same reason, Mt19937 with shuffle() for host/classify/svm_grid.cpp's folds.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <span>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace vkt {

inline constexpr uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ull;

// splitmix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mix.
constexpr uint64_t splitmix64_mix(uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}
// One splitmix64 step from x: mix(x + gamma). Also a good hash of x.
constexpr uint64_t splitmix64(uint64_t x) { return splitmix64_mix(x + kGoldenGamma); }

// splitmix64 stream from the given state.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t state) : s_(state) {}
  uint64_t next() { return splitmix64_mix(s_ += kGoldenGamma); }

 private:
  uint64_t s_;
};

// xoshiro256** (Blackman, Vigna 2018), its state four splitmix64 outputs of the seed.
class Xoshiro256ss {
 public:
  explicit Xoshiro256ss(uint64_t seed) {
    SplitMix64 sm(seed);
    for (auto& s : s_) s = sm.next();
  }
  uint64_t next() {
    uint64_t r = rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return r;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// std::mt19937_64 (its sequence is fixed by the standard; its distributions are not).
class Mt19937_64 {
 public:
  explicit Mt19937_64(uint64_t seed) : g_(seed) {}
  uint64_t next() { return g_(); }
  // The engine itself, for code that takes a standard engine (fusion::iso8608_profile).
  std::mt19937_64& engine() { return g_; }

 private:
  std::mt19937_64 g_;
};

// std::mt19937's 32-bit words (the sequence is fixed by the standard) and integers in [0, range)
// drawn from them as libstdc++ 12's uniform_int_distribution draws them (Lemire's nearly
// divisionless method), written out so that shuffle() gives the same order on every library.
class Mt19937 {
 public:
  explicit Mt19937(uint32_t seed) : g_(seed) {}
  uint32_t next32() { return uint32_t(g_()); }
  // Uniform in [0, range), range >= 1 (Lemire 2019, "Fast random integer generation in an
  // interval"): a word times range, redrawn while the low half falls in the biased sliver.
  uint32_t below(uint32_t range) {
    uint64_t product = uint64_t(next32()) * range;
    if (uint32_t(product) < range) {
      const uint32_t threshold = uint32_t(-range) % range;
      while (uint32_t(product) < threshold) product = uint64_t(next32()) * range;
    }
    return uint32_t(product >> 32);
  }

 private:
  std::mt19937 g_;
};

// Fisher-Yates as libstdc++ 12's std::shuffle runs it over std::mt19937: the same order, on
// any standard library (svm_grid.cpp's folds have been drawn this way since its first version,
// and every SVM and fusion figure depends on them). Short ranges (n * n below 2^32) take two
// swap positions from one draw, as libstdc++ does.
template <class T>
void shuffle(std::span<T> v, Mt19937& g) {
  const uint64_t n = v.size();
  if (n < 2) return;
  if (n >= (uint64_t(1) << 32)) throw std::length_error("shuffle: more than 2^32 - 1 elements");
  size_t i = 1;
  if (0xffffffffull / n >= n) {
    if (n % 2 == 0) std::swap(v[i++], v[g.below(2)]);  // the rest then comes in pairs
    while (i != n) {
      const uint64_t r = i + 1;  // positions [0, r) for element i, [0, r + 1) for i + 1
      const uint32_t x = g.below(uint32_t(r * (r + 1)));
      std::swap(v[i++], v[x / (r + 1)]);
      std::swap(v[i++], v[x % (r + 1)]);
    }
    return;
  }
  for (; i < n; ++i) std::swap(v[i], v[g.below(uint32_t(i + 1))]);
}

// Uniform and normal numbers of type Real (float or double) from Engine's 64-bit words.
template <class Engine, class Real = double>
class Random : public Engine {
  static_assert(std::is_same_v<Real, float> || std::is_same_v<Real, double>);

 public:
  using Engine::Engine;
  using Engine::next;

  // [0, 1) from the top 24 (float) or 53 (double) bits: every value exactly representable.
  Real uniform() {
    if constexpr (std::is_same_v<Real, float>)
      return float(next() >> 40) * (1.0f / 16777216.0f);
    else
      return double(next() >> 11) * 0x1.0p-53;
  }
  Real uniform(Real lo, Real hi) { return lo + (hi - lo) * uniform(); }
  // [lo, hi] by truncating a uniform.
  int integer(int lo, int hi) { return lo + int(uniform() * Real(hi - lo + 1)); }
  // Box-Muller, one value per call (two uniforms). u1 = 0 would be log(0): it is raised to a
  // tiny value (float: 1e-7, about the second-smallest uniform; double: 1e-300).
  Real normal() {
    const Real tiny = std::is_same_v<Real, float> ? Real(1e-7f) : Real(1e-300);
    Real u1 = std::max(uniform(), tiny), u2 = uniform();
    return std::sqrt(Real(-2) * std::log(u1)) * std::cos(Real(2) * std::numbers::pi_v<Real> * u2);
  }
  // Exponential with the given mean, by inversion.
  Real exponential(Real mean) {
    const Real tiny = std::is_same_v<Real, float> ? Real(1e-7f) : Real(1e-300);
    return -mean * std::log(std::max(uniform(), tiny));
  }
};

}  // namespace vkt
