// SPDX-License-Identifier: Apache-2.0
#version 450
// Binning, step 1 of 3: an integer atomic count per cell (the cell from grid_cell.glsl, the
// same operations as vkt::grid::bin_point; |z| >= 2048 m is dropped too). The value the
// atomic returns is the point's rank in its cell; it is kept (rank[i]) so that the scatter
// needs no second atomic. Only x, y, z are read and one word is written: on llvmpipe every
// component of a load or store is a scalar access per lane.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grid_cell.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) writeonly buffer Rank { uint rank[]; };
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.points) return;
  vec3 q = points[i].xyz;
  vec2 frac;
  uint cell = grid_cell_frac(q, pc.cells_per_side, pc.half_extent, pc.inv_cell, frac);
  if (cell != 0xffffffffu && abs(q.z) < 2048.0) rank[i] = atomicAdd(counts[cell], 1u);
}
