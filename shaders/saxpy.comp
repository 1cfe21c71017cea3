// SPDX-License-Identifier: Apache-2.0
#version 450
// y[i] = a * x[i] + y[i]: the map kernel of the runtime's tests and `vkterrain selfcheck`.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) buffer Y { float y[]; };
layout(push_constant) uniform Push {
  uint n;
  float a;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  // precise: no contraction to fma, so the result is bit-identical to the CPU's a * x + y.
  if (i < pc.n) {
    precise float r = pc.a * x[i] + y[i];
    y[i] = r;
  }
}
