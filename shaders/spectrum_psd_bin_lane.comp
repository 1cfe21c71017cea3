// SPDX-License-Identifier: Apache-2.0
#version 450
// spectrum_psd_bin.comp for CPU Vulkan drivers (lavapipe): one invocation per profile, so the eight
// lanes of a SIMD vector walk the same band rule together (uniform loop bounds, no integer
// division per value, one rule load per band for eight profiles; one vec4 store per four
// bands when the band count is a multiple of 4). Same definitions.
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
  uint live;  // bands from here on are above Nyquist: 0 without reading a rule
} pc;

const uint kNoBin = 0xffffffffu;

layout(std430, binding = 2) writeonly buffer Out4 { vec4 B4[]; };    // the same, bands % 4 == 0

float band_value(uint b, uint base) {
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
  return value;
}

void main() {
  uint profile = pc.first + gl_GlobalInvocationID.x;
  if (profile >= pc.count) return;
  uint base = profile * pc.bins, out_base = profile * pc.bands;
  if ((pc.bands & 3u) == 0u) {  // rows of whole vec4s: one store per four bands
    uint b = 0u;
    for (; b < pc.live; b += 4u) {
      B4[(out_base + b) / 4u] = vec4(band_value(b, base), band_value(b + 1u, base),
                                     band_value(b + 2u, base), band_value(b + 3u, base));
    }
    for (; b < pc.bands; b += 4u) B4[(out_base + b) / 4u] = vec4(0.0);
  } else {
    uint b = 0u;
    for (; b < pc.live; ++b) B[out_base + b] = band_value(b, base);
    for (; b < pc.bands; ++b) B[out_base + b] = 0.0;
  }
}
