// SPDX-License-Identifier: Apache-2.0
// Philox4x32-10 (Salmon et al., "Parallel random numbers: as easy as 1, 2, 3", SC'11): a
// counter-based generator. The same function is written in shaders/rng.glsl, so the CPU
// reference and the GPU draw bit-identical numbers for the same (key, counter).
//
// Project convention (see host/mrf/README.md): key = {seed, stream}; counter = four words
// naming the draw (for the Gibbs sweeps: {cell block, sweep, colour, 0}).
#pragma once
#include <array>
#include <cstdint>

namespace vkt {

using Philox4x32Counter = std::array<uint32_t, 4>;
using Philox4x32Key = std::array<uint32_t, 2>;

namespace philox_detail {
constexpr uint32_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;  // round multipliers
constexpr uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;  // Weyl key increments

constexpr void mulhilo(uint32_t a, uint32_t b, uint32_t& hi, uint32_t& lo) {
  uint64_t p = uint64_t(a) * uint64_t(b);
  hi = uint32_t(p >> 32);
  lo = uint32_t(p);
}
}  // namespace philox_detail

// Ten rounds; the key is bumped between rounds (nine bumps), as in Random123's philox4x32_R.
constexpr Philox4x32Counter philox4x32_10(Philox4x32Counter c, Philox4x32Key k) {
  using namespace philox_detail;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) {
      k[0] += kW0;
      k[1] += kW1;
    }
    uint32_t hi0 = 0, lo0 = 0, hi1 = 0, lo1 = 0;
    mulhilo(kM0, c[0], hi0, lo0);
    mulhilo(kM1, c[2], hi1, lo1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
  }
  return c;
}

// A uniform float in [0, 1) from the top 24 bits of a word: exact, identical to rng.glsl.
constexpr float philox_uniform(uint32_t word) { return float(word >> 8) * 5.9604644775390625e-8f; }

}  // namespace vkt
