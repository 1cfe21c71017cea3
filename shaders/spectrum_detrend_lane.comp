// SPDX-License-Identifier: Apache-2.0
#version 450
// spectrum_detrend.comp for CPU Vulkan drivers (lavapipe): one invocation per profile, so eight
// profiles share a SIMD vector and no barrier is needed. Same definitions as spectrum_detrend.comp.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer In { float x[]; };
layout(std430, binding = 1) writeonly buffer Out { float y[]; };
layout(std430, binding = 2) readonly buffer Twiddle { vec2 tw[]; };
layout(push_constant) uniform Push {
  uint len;
  uint count;
  uint first;
  uint mode;
  uint window;
} pc;

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * pc.len;
  float centre = 0.5 * float(pc.len - 1);
  float s0 = 0.0, s1 = 0.0;
  for (uint n = 0; n < pc.len; ++n) {
    float v = x[base + n];
    s0 += v;
    s1 += (float(n) - centre) * v;
  }
  float L = float(pc.len);
  float mean = pc.mode >= 1 ? s0 / L : 0.0;
  float slope = pc.mode == 2 ? s1 / (L * (L * L - 1.0) / 12.0) : 0.0;
  for (uint n = 0; n < pc.len; ++n) {
    float v = x[base + n] - mean - slope * (float(n) - centre);
    if (pc.window == 1) v *= 0.5 - 0.5 * tw[n].x;
    y[base + n] = v;
  }
}
