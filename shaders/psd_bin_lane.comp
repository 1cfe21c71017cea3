#version 450
// psd_bin.comp for CPU Vulkan drivers (lavapipe): one invocation per profile, so the eight
// lanes of a SIMD vector walk the same band rule together (uniform loop bounds, no integer
// division per value, one rule load per band for eight profiles). Same definitions.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Spectrum { float S[]; };  // count x bins
layout(std430, binding = 1) readonly buffer Rules { uvec4 rules[]; };  // (first, count, lo, weight bits)
layout(std430, binding = 2) writeonly buffer Out { float B[]; };      // count x bands
layout(push_constant) uniform Push {
  uint bins;
  uint bands;
  uint count;
  uint first;
} pc;

const uint kNoBin = 0xffffffffu;

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * pc.bins, out_base = profile * pc.bands;
  for (uint b = 0u; b < pc.bands; ++b) {
    uvec4 r = rules[b];
    float value = 0.0;
    if (r.y > 0u) {
      float sum = 0.0;
      for (uint k = 0u; k < r.y; ++k) sum += S[base + r.x + k];
      value = sum / float(r.y);
    } else if (r.z != kNoBin) {
      float w = uintBitsToFloat(r.w);
      value = (1.0 - w) * S[base + r.z] + w * S[base + r.z + 1u];
    }
    B[out_base + b] = value;
  }
}
