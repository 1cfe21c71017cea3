#version 450
// Binning, step 3 of 3: every binned point is copied to its cell's range of sorted[] (slot from
// an integer atomic cursor; the order inside a cell is therefore not fixed).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

struct Point { float x, y, z, intensity; };
layout(std430, binding = 0) readonly buffer Points { Point points[]; };
layout(std430, binding = 1) readonly buffer CellOf { uint cell_of[]; };
layout(std430, binding = 2) buffer Cursor { uint cursor[]; };
layout(std430, binding = 3) writeonly buffer Sorted { Point sorted_points[]; };
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.points) return;
  uint cell = cell_of[i];
  if (cell == 0xffffffffu) return;
  uint slot = atomicAdd(cursor[cell], 1u);
  sorted_points[slot] = points[i];
}
