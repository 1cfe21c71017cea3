// SPDX-License-Identifier: Apache-2.0
#version 450
// Test kernel for the Gibbs sweeps' generator (tests/common/philox_test.cpp): out[i] =
// philox4x32_10(counters[i], key) and the exp_neg() of a given argument, so the C++ and GLSL
// twins can be compared word for word.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Counters { uvec4 counters[]; };
layout(std430, binding = 1) writeonly buffer Words { uvec4 words[]; };
layout(std430, binding = 2) readonly buffer Args { float args[]; };
layout(std430, binding = 3) writeonly buffer Exps { float exps[]; };
layout(push_constant) uniform Push {
  uint n;
  uint key0, key1;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.n) return;
  words[i] = philox4x32_10(counters[i], uvec2(pc.key0, pc.key1));
  exps[i] = exp_neg(args[i]);
}
