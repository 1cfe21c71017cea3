// SPDX-License-Identifier: Apache-2.0
#version 450
// Batched real FFT, one invocation per profile, held in registers (fft_reg.glsl): for CPU
// Vulkan drivers (lavapipe). One vec4 load per two packed inputs, one vec2 store per output.
// Same packing and post-twiddle as spectrum_fft_r2c.comp (real FFT of L = 2M via a complex FFT of M).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint LOG2M = 8;
#include "fft_reg.glsl"

layout(std430, binding = 0) readonly buffer In { vec4 z[]; };     // count x M/2 (two complex)
layout(std430, binding = 1) writeonly buffer Out { vec2 X[]; };   // count x (M + 1)
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };  // unused (same bindings)
layout(push_constant) uniform Push {
  uint count;
  uint first;
} pc;

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * (M / 2u);
  [[unroll]] for (uint i = 0u; i < M / 2u; ++i) {
    vec4 v = z[base + i];
    a[2u * i] = v.xy;
    a[2u * i + 1u] = v.zw;
  }
  fft_reg_forward();
  uint out_base = profile * (M + 1u);
  [[unroll]] for (uint k = 0u; k <= M; ++k) X[out_base + k] = fft_reg_output(k);
}
