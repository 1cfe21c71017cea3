// SPDX-License-Identifier: Apache-2.0
#version 450
// One-sided spectrum from the real FFT (host/spectral/spectrum.h): density
// P[k] = c_k |X[k]|^2 scale, scale = dx / sum(w^2), c_k = 2 except DC and Nyquist (L even);
// or magnitude |X[k]|.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Spectrum { vec2 X[]; };  // count x bins
layout(std430, binding = 1) writeonly buffer Out { float P[]; };     // count x bins
layout(push_constant) uniform Push {
  uint bins;  // L/2 + 1
  uint count;
  uint first;
  uint magnitude;
  float scale;
} pc;

// Grid-stride over the flattened count x bins values: a bounded number of workgroups (each
// costs a task on CPU drivers).
void main() {
  uint total = (pc.count - pc.first) * pc.bins;
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint e = gl_GlobalInvocationID.x; e < total; e += stride) {
    uint at = pc.first * pc.bins + e;
    uint k = at % pc.bins;
    vec2 x = X[at];
    float power = x.x * x.x + x.y * x.y;
    if (pc.magnitude == 1u) {
      P[at] = sqrt(power);
    } else {
      float c = (k == 0u || k == pc.bins - 1u) ? 1.0 : 2.0;
      P[at] = c * pc.scale * power;
    }
  }
}
