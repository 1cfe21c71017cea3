// SPDX-License-Identifier: Apache-2.0
#version 450
// Post-twiddle of the real FFT (global-memory path): Z = FFT_M of the packed profile ->
// X[k] = E[k] + W_L^k O[k], k = 0..M (see spectrum_fft_r2c.comp).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { vec2 Z[]; };   // count x M
layout(std430, binding = 1) writeonly buffer Dst { vec2 X[]; };  // count x (M + 1)
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint count;
  uint first;
  uint m;
} pc;

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }

void main() {
  uint k = gl_GlobalInvocationID.x;
  uint profile = pc.first + gl_GlobalInvocationID.y;
  if (k > pc.m || profile >= pc.count) return;
  uint base = profile * pc.m;
  uint mask = pc.m - 1u;
  vec2 zk = Z[base + (k & mask)];
  vec2 zc = Z[base + ((pc.m - k) & mask)];
  zc.y = -zc.y;
  vec2 e = 0.5 * (zk + zc);
  vec2 d = 0.5 * (zk - zc);
  vec2 o = vec2(d.y, -d.x);
  X[profile * (pc.m + 1u) + k] = e + cmul(tw[k], o);
}
