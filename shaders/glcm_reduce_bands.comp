#version 450
// Sums the per-band histograms of glcm_count_private.comp: out[n][a][e] = sum_b in[n][b][a][e].
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Bands { uint band_counts[]; };  // [image][band][offset][L*L]
layout(std430, binding = 1) buffer Counts { uint counts[]; };               // [image][offset][L*L]
layout(push_constant) uniform Push {
  uint per_image;  // offsets x L x L
  uint bands;
  uint total;      // images x per_image
} pc;

void main() {
  uint e = gl_GlobalInvocationID.x;
  if (e >= pc.total) return;
  uint n = e / pc.per_image, k = e - n * pc.per_image;
  uint s = 0u;
  for (uint b = 0; b < pc.bands; ++b) s += band_counts[(n * pc.bands + b) * pc.per_image + k];
  counts[e] = s;
}
