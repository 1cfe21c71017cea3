// SPDX-License-Identifier: Apache-2.0
#version 450
// One Stockham stage (radix 2 or 4) of the batched complex FFT of length M in global memory,
// for lengths whose M complex values do not fit in shared memory (host/spectral/spectrum.h).
// Same indexing as spectrum_fft_r2c.comp: butterfly i, k = i mod p, inputs i + r M/R, outputs
// (i - k) R + k + r p. Twiddles tw[j] = exp(-2 pi i j / 2M).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { vec2 src[]; };  // count x M
layout(std430, binding = 1) writeonly buffer Dst { vec2 dst[]; }; // count x M
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint count;
  uint first;
  uint m;
  uint p;      // size of the sub-transforms done so far
  uint radix;  // 2 or 4
} pc;

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
vec2 minus_i(vec2 a) { return vec2(a.y, -a.x); }

void main() {
  uint i = gl_GlobalInvocationID.x;
  uint profile = pc.first + gl_GlobalInvocationID.y;
  uint q = pc.m / pc.radix;
  if (i >= q || profile >= pc.count) return;
  uint base = profile * pc.m;
  uint k = i & (pc.p - 1u);
  uint stride = pc.m / (pc.radix == 4u ? 2u * pc.p : pc.p);  // W_{Rp}^k = tw[k * stride]
  uint j = base + (i - k) * pc.radix + k;
  if (pc.radix == 2u) {
    vec2 u0 = src[base + i];
    vec2 u1 = cmul(src[base + i + q], tw[k * stride]);
    dst[j] = u0 + u1;
    dst[j + pc.p] = u0 - u1;
    return;
  }
  vec2 u0 = src[base + i];
  vec2 u1 = cmul(src[base + i + q], tw[k * stride]);
  vec2 u2 = cmul(src[base + i + 2u * q], tw[2u * k * stride]);
  vec2 u3 = cmul(src[base + i + 3u * q], tw[3u * k * stride]);
  vec2 a0 = u0 + u2, a1 = u0 - u2, a2 = u1 + u3, a3 = minus_i(u1 - u3);
  dst[j] = a0 + a2;
  dst[j + pc.p] = a1 + a3;
  dst[j + 2u * pc.p] = a0 - a2;
  dst[j + 3u * pc.p] = a1 - a3;
}
