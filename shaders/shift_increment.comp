// SPDX-License-Identifier: Apache-2.0
#version 450
// dst[i] = src[(i + 1) % n] + 1: each dispatch reads what its neighbour invocation of the
// previous dispatch wrote, so a missing barrier between dispatches gives a wrong result.
// Used by the runtime's 1,000-dependent-dispatch test and the dispatch-overhead benchmark.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) writeonly buffer Dst { uint dst[]; };
layout(push_constant) uniform Push { uint n; } pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < pc.n) dst[i] = src[(i + 1u) % pc.n] + 1u;
}
