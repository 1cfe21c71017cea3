// SPDX-License-Identifier: Apache-2.0
#version 450
// Batched real FFT, one invocation per profile (host/spectral/spectrum.h): for CPU Vulkan
// drivers (lavapipe), where invocations are SIMD lanes. Eight lanes run the same radix-4
// Stockham FFT on eight profiles in lockstep with uniform indices, without shared memory and
// without barriers (which cost a coroutine switch per SIMD chunk there). GPUs use spectrum_fft_r2c.comp.
// Same packing, stages and post-twiddle as spectrum_fft_r2c.comp; the ping-pong arrays are private.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint LOG2M = 8;

layout(std430, binding = 0) readonly buffer In { vec2 z[]; };     // count x M
layout(std430, binding = 1) writeonly buffer Out { vec2 X[]; };   // count x (M + 1)
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint count;
  uint first;
} pc;

const uint M = 1u << LOG2M;
const uint Q = M / 4u;
vec2 a[M];
vec2 b[M];

vec2 cmul(vec2 u, vec2 v) { return vec2(u.x * v.x - u.y * v.y, u.x * v.y + u.y * v.x); }
vec2 minus_i(vec2 u) { return vec2(u.y, -u.x); }

void radix4_stage(uint p, bool a_to_b) {
  uint stride = M / (2u * p);
  for (uint i = 0; i < Q; ++i) {
    uint k = i & (p - 1u);
    vec2 u0, u1, u2, u3;
    if (a_to_b) {
      u0 = a[i]; u1 = a[i + Q]; u2 = a[i + 2u * Q]; u3 = a[i + 3u * Q];
    } else {
      u0 = b[i]; u1 = b[i + Q]; u2 = b[i + 2u * Q]; u3 = b[i + 3u * Q];
    }
    u1 = cmul(u1, tw[k * stride]);
    u2 = cmul(u2, tw[2u * k * stride]);
    u3 = cmul(u3, tw[3u * k * stride]);
    vec2 a0 = u0 + u2, a1 = u0 - u2, a2 = u1 + u3, a3 = minus_i(u1 - u3);
    uint j = (i - k) * 4u + k;
    if (a_to_b) {
      b[j] = a0 + a2; b[j + p] = a1 + a3; b[j + 2u * p] = a0 - a2; b[j + 3u * p] = a1 - a3;
    } else {
      a[j] = a0 + a2; a[j + p] = a1 + a3; a[j + 2u * p] = a0 - a2; a[j + 3u * p] = a1 - a3;
    }
  }
}

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * M;
  bool in_a = true;
  uint p = 1u;
  if ((LOG2M & 1u) == 1u) {  // radix-2 stage p = 1 straight from the input
    for (uint i = 0; i < M / 2u; ++i) {
      vec2 u0 = z[base + i], u1 = z[base + i + M / 2u];
      a[2u * i] = u0 + u1;
      a[2u * i + 1u] = u0 - u1;
    }
    p = 2u;
  } else {
    for (uint i = 0; i < M; ++i) a[i] = z[base + i];
  }
  for (; p < M; p *= 4u) {
    radix4_stage(p, in_a);
    in_a = !in_a;
  }
  uint out_base = profile * (M + 1u);
  for (uint k = 0; k <= M; ++k) {
    vec2 zk = in_a ? a[k & (M - 1u)] : b[k & (M - 1u)];
    vec2 zc = in_a ? a[(M - k) & (M - 1u)] : b[(M - k) & (M - 1u)];
    zc.y = -zc.y;
    vec2 e = 0.5 * (zk + zc);
    vec2 o = minus_i(0.5 * (zk - zc));
    X[out_base + k] = e + cmul(tw[k], o);
  }
}
