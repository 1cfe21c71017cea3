// SPDX-License-Identifier: Apache-2.0
#version 450
// GLCM normalisation (host/texture/glcm_vulkan.cpp): counts -> p(i,j) = (c(i,j) [+ c(j,i)]) *
// scale[offset], where scale = 1 / (pairs x (2 if symmetric)) [/ offsets when averaging].
// With `average` the offsets' normalised matrices are summed into one matrix per image.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };  // [image][offset][L][L]
layout(std430, binding = 1) readonly buffer Scale { vec2 scale[]; };    // per offset, float-float
layout(std430, binding = 2) buffer Matrices { float matrices[]; };      // [matrix][L][L]
layout(push_constant) uniform Push {
  uint levels;
  uint offset_count;
  uint matrices_out;  // matrices in this chunk
  uint symmetric;
  uint average;
} pc;

float entry(uint m, uint a, uint i, uint j) {
  uint base = m * pc.levels * pc.levels;
  uint c = counts[base + i * pc.levels + j];
  if (pc.symmetric != 0u) c += counts[base + j * pc.levels + i];
  return float(c) * scale[a].x;
}

void main() {
  uint e = gl_GlobalInvocationID.x;
  uint LL = pc.levels * pc.levels;
  if (e >= pc.matrices_out * LL) return;
  uint m = e / LL, ij = e - m * LL, i = ij / pc.levels, j = ij - i * pc.levels;
  float p;
  if (pc.average != 0u) {
    p = 0.0;
    for (uint a = 0; a < pc.offset_count; ++a) p += entry(m * pc.offset_count + a, a, i, j);
  } else {
    p = entry(m, m % pc.offset_count, i, j);
  }
  matrices[e] = p;
}
