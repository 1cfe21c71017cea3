// SPDX-License-Identifier: Apache-2.0
#version 450
// After gibbs_tiled's dispatches with the early stop (host/mrf/gibbs.cpp): how many of them ran
// is known only on the device. Dispatch d reads label buffer d mod 2 (0: the caller's labels,
// 1: the scratch buffer) and writes the other; each writes d + 1 to counts[marker_slot]. When
// the last one that ran wrote the scratch buffer (marker odd), its labels are copied back.
// One invocation per cell.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 1) readonly buffer Scratch { uint scratch[]; };
layout(std430, binding = 2) writeonly buffer Labels { uint labels[]; };
layout(push_constant) uniform Push {
  uint cells, marker_slot, pad0, pad1;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.cells || (counts[pc.marker_slot] & 1u) == 0u) return;
  labels[i] = scratch[i];
}
