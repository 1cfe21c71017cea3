// SPDX-License-Identifier: Apache-2.0
#version 450
// Sums the per-band histograms of glcm_count_private.comp: out[n][e] = sum_b in[n][b][e], e over
// offsets x L x L. Invocation (e, image n): a 2-D grid, so no integer division (lavapipe divides
// lane by lane).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Bands { uint band_counts[]; };  // [image][band][offset][L*L]
layout(std430, binding = 1) buffer Counts { uint counts[]; };               // [image][offset][L*L]
layout(push_constant) uniform Push {
  uint per_image;  // offsets x L x L
  uint bands;
  uint images;
} pc;

void main() {
  uint e = gl_GlobalInvocationID.x, n = gl_GlobalInvocationID.y;
  if (e >= pc.per_image || n >= pc.images) return;
  uint src = n * pc.bands * pc.per_image + e;
  uint s = band_counts[src];
  for (uint b = 1; b < pc.bands; ++b) s += band_counts[src + b * pc.per_image];
  counts[n * pc.per_image + e] = s;
}
