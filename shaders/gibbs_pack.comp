// SPDX-License-Identifier: Apache-2.0
#version 450
// labels (one uint per cell) -> packed bytes for gibbs_chromatic (4 cells per word, row pitch
// ceil(cols / 4) words; padding bytes hold 3 = unknown). One invocation per word.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 1) writeonly buffer Packed { uint packed_labels[]; };
layout(push_constant) uniform Push {
  uint rows, cols, pitch, pad;
} pc;

void main() {
  uint w = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
  if (w >= pc.pitch || y >= pc.rows) return;
  uint word = 0u;
  for (uint b = 0u; b < 4u; ++b) {
    uint x = 4u * w + b;
    uint l = x < pc.cols ? labels[y * pc.cols + x] : 3u;
    word |= (l & 255u) << (8u * b);
  }
  packed_labels[y * pc.pitch + w] = word;
}
