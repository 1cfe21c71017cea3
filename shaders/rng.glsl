// SPDX-License-Identifier: Apache-2.0
// Philox4x32-10 counter-based generator, bit-identical to host/common/philox.h, and the
// uniform float built from it. key = (seed, stream); counter = four words naming the draw.
#ifndef VKT_RNG_GLSL
#define VKT_RNG_GLSL

uvec4 philox4x32_10(uvec4 c, uvec2 k) {
  const uint M0 = 0xD2511F53u, M1 = 0xCD9E8D57u;
  const uint W0 = 0x9E3779B9u, W1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    if (round > 0) k += uvec2(W0, W1);
    uint hi0, lo0, hi1, lo1;
    umulExtended(M0, c.x, hi0, lo0);
    umulExtended(M1, c.z, hi1, lo1);
    c = uvec4(hi1 ^ c.y ^ k.x, lo1, hi0 ^ c.w ^ k.y, lo0);
  }
  return c;
}

// [0, 1) from the top 24 bits: exact (2^-24 scaling), identical to philox_uniform() in C++.
float philox_uniform(uint word) { return float(word >> 8u) * 5.9604644775390625e-8; }

#endif
