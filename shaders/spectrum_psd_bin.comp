// SPDX-License-Identifier: Apache-2.0
#version 450
// The spectrum averaged onto a frequency grid (host/spectral/spectrum.h, BandRule): a band
// with bins takes their mean, an empty band the spectrum interpolated at its centre, a band
// above the Nyquist frequency 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

struct Rule {
  uint first;
  uint count;
  uint lo;
  float weight;
};
layout(std430, binding = 0) readonly buffer Spectrum { float S[]; };  // count x bins
layout(std430, binding = 1) readonly buffer Rules { Rule rules[]; };  // bands
layout(std430, binding = 2) writeonly buffer Out { float B[]; };      // count x bands
layout(push_constant) uniform Push {
  uint bins;
  uint bands;
  uint count;
  uint first;
} pc;

const uint kNoBin = 0xffffffffu;

float band_value(Rule rule, uint base) {
  float value = 0.0;
  if (rule.count > 0u) {
    float sum = 0.0;
    for (uint k = 0; k < rule.count; ++k) sum += S[base + rule.first + k];
    value = sum / float(rule.count);
  } else if (rule.lo != kNoBin) {
    value = (1.0 - rule.weight) * S[base + rule.lo] + rule.weight * S[base + rule.lo + 1u];
  }
  return value;
}

// Grid-stride over the flattened count x bands values (see spectrum_psd.comp).
void main() {
  uint total = (pc.count - pc.first) * pc.bands;
  uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
  for (uint e = gl_GlobalInvocationID.x; e < total; e += stride) {
    uint profile = pc.first + e / pc.bands;
    uint b = e % pc.bands;
    B[profile * pc.bands + b] = band_value(rules[b], profile * pc.bins);
  }
}

