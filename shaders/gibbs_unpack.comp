// SPDX-License-Identifier: Apache-2.0
#version 450
// Packed bytes of gibbs_chromatic -> labels (one uint per cell). One invocation per cell.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Packed { uint packed_labels[]; };
layout(std430, binding = 1) writeonly buffer Labels { uint labels[]; };
layout(push_constant) uniform Push {
  uint rows, cols, pitch, pad;
} pc;

void main() {
  uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
  if (x >= pc.cols || y >= pc.rows) return;
  labels[y * pc.cols + x] = (packed_labels[y * pc.pitch + x / 4u] >> (8u * (x & 3u))) & 255u;
}
