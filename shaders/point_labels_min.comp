// SPDX-License-Identifier: Apache-2.0
#version 450
// Per-point labels, step 1 of 3: each cell's lowest quantised z (32-bit integer atomicMin;
// the buffer is filled with kNoPoint before).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "point_labels.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) buffer CellMin { int cell_min[]; };

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.points) return;
  int z;
  uint cell = point_cell(points[i].xyz, z);
  if (cell != 0xffffffffu) atomicMin(cell_min[cell], z);
}
