// SPDX-License-Identifier: Apache-2.0
#version 450
// Batched real FFT of length L = 2M in shared memory (host/spectral/spectrum.h).
// The real profile x[0..L) is read as M complex values z[n] = x[2n] + i x[2n+1]; Z = FFT_M(z) by
// Stockham autosort (one radix-2 stage when log2 M is odd, then radix-4 stages; each invocation
// owns one radix-4 butterfly, M/4 invocations per profile, local_size_y profiles per group);
// then the post-twiddle X[k] = E[k] + W_L^k O[k], E = (Z[k] + conj Z[M-k]) / 2,
// O = (Z[k] - conj Z[M-k]) / 2i, for k = 0..M. Twiddles tw[j] = exp(-2 pi i j / L), j < L,
// come from the host (double, rounded once).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint LOG2M = 8;
layout(constant_id = 4) const uint SHARED_COMPLEX = 256;  // local_size_y * M

layout(std430, binding = 0) readonly buffer In { vec2 z[]; };     // count x M (the real input)
layout(std430, binding = 1) writeonly buffer Out { vec2 X[]; };   // count x (M + 1)
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint count;
  uint first;  // first profile of this dispatch
} pc;

const uint M = 1u << LOG2M;
const uint Q = M / 4u;
shared vec2 s[SHARED_COMPLEX];

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
vec2 minus_i(vec2 a) { return vec2(a.y, -a.x); }

void main() {
  uint i = gl_LocalInvocationID.x;  // butterfly 0..Q-1
  uint base = gl_LocalInvocationID.y * M;
  uint profile = pc.first + gl_WorkGroupID.x * gl_WorkGroupSize.y + gl_LocalInvocationID.y;
  bool live = profile < pc.count;

  for (uint r = 0; r < 4u; ++r) s[base + i + r * Q] = live ? z[profile * M + i + r * Q] : vec2(0.0);
  barrier();

  uint p = 1u;
  if ((LOG2M & 1u) == 1u) {  // radix-2 stage, p = 1: butterflies i and i + Q, no twiddle
    vec2 a0 = s[base + i], a1 = s[base + i + 2u * Q];
    vec2 b0 = s[base + i + Q], b1 = s[base + i + 3u * Q];
    barrier();
    s[base + 2u * i] = a0 + a1;
    s[base + 2u * i + 1u] = a0 - a1;
    s[base + 2u * (i + Q)] = b0 + b1;
    s[base + 2u * (i + Q) + 1u] = b0 - b1;
    barrier();
    p = 2u;
  }
  for (; p < M; p *= 4u) {
    uint k = i & (p - 1u);
    uint stride = M / (2u * p);  // W_{4p}^{k} = tw[k * stride]
    vec2 u0 = s[base + i];
    vec2 u1 = cmul(s[base + i + Q], tw[k * stride]);
    vec2 u2 = cmul(s[base + i + 2u * Q], tw[2u * k * stride]);
    vec2 u3 = cmul(s[base + i + 3u * Q], tw[3u * k * stride]);
    barrier();
    vec2 a0 = u0 + u2, a1 = u0 - u2, a2 = u1 + u3, a3 = minus_i(u1 - u3);
    uint j = base + (i - k) * 4u + k;
    s[j] = a0 + a2;
    s[j + p] = a1 + a3;
    s[j + 2u * p] = a0 - a2;
    s[j + 3u * p] = a1 - a3;
    barrier();
  }

  if (!live) return;
  uint out_base = profile * (M + 1u);
  for (uint r = 0; r < 5u; ++r) {
    uint k = i + r * Q;
    if (r == 4u && i != 0u) break;  // k = M once per profile
    vec2 zk = s[base + (k & (M - 1u))];
    vec2 zc = s[base + ((M - k) & (M - 1u))];
    zc.y = -zc.y;
    vec2 e = 0.5 * (zk + zc);
    vec2 o = minus_i(0.5 * (zk - zc));
    X[out_base + k] = e + cmul(tw[k], o);
  }
}
