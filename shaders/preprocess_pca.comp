// SPDX-License-Identifier: Apache-2.0
#version 450
// Preprocessing projection (host/classify/preprocess.h): for query q and output column k,
//   y[q][k] = sum_d (x[q][d] * a[d] + c[d]) * W[d][k]        (project = 1)
//   y[q][k] = x[q][k] * a[k] + c[k]                          (project = 0, K = D)
// a, c fold the normaliser and the PCA mean together: x' = (x - offset) * scale - mean.
// W is D x K (block-diagonal when PCA was fitted per feature group). One invocation per output.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer X { float x[]; };      // N x D
layout(std430, binding = 1) readonly buffer A { float a[]; };      // D
layout(std430, binding = 2) readonly buffer Cc { float c[]; };     // D
layout(std430, binding = 3) readonly buffer W { float w[]; };      // D x K
layout(std430, binding = 4) writeonly buffer Y { float y[]; };     // N x K
layout(push_constant) uniform Push {
  uint rows;
  uint dims;
  uint outputs;
  uint project;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.rows * pc.outputs) return;
  uint q = i / pc.outputs, k = i % pc.outputs;
  uint row = q * pc.dims;
  if (pc.project == 0) {
    precise float v = x[row + k] * a[k] + c[k];
    y[i] = v;
    return;
  }
  float acc = 0.0;
  for (uint d = 0; d < pc.dims; ++d) {
    float v = x[row + d] * a[d] + c[d];
    acc += v * w[d * pc.outputs + k];
  }
  y[i] = acc;
}
