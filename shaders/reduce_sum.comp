// SPDX-License-Identifier: Apache-2.0
#version 450
// One level of a parallel sum: each workgroup adds up to 2 * local_size_x inputs in shared
// memory (a tree, so no assumption on the subgroup size) and writes one partial sum. The host
// repeats it until one value is left (runtime tests, reduce_sum in host/common).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer In { float values[]; };
layout(std430, binding = 1) writeonly buffer Out { float partial[]; };
layout(push_constant) uniform Push { uint n; } pc;

shared float scratch[gl_WorkGroupSize.x];

void main() {
  uint local = gl_LocalInvocationID.x;
  uint base = gl_WorkGroupID.x * gl_WorkGroupSize.x * 2u + local;
  float s = 0.0;
  if (base < pc.n) s = values[base];
  if (base + gl_WorkGroupSize.x < pc.n) s += values[base + gl_WorkGroupSize.x];
  scratch[local] = s;
  barrier();
  for (uint stride = gl_WorkGroupSize.x / 2u; stride > 0u; stride >>= 1u) {
    if (local < stride) scratch[local] += scratch[local + stride];
    barrier();
  }
  if (local == 0u) partial[gl_WorkGroupID.x] = scratch[0];
}
