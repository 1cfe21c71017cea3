#version 450
// Binning, step 3 of 3: every binned point's x, y, z go to sorted[offsets[cell] + rank], the
// rank its counting atomic returned (so the order inside a cell is that of the atomics: not
// fixed). The cell is recomputed (grid_cell.glsl) rather than stored: on llvmpipe every
// memory access is scalarised per lane, arithmetic is cheap. The 4th component is not copied.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grid_cell.glsl"

struct Point { float x, y, z, intensity; };
layout(std430, binding = 0) readonly buffer Points { Point points[]; };
layout(std430, binding = 1) readonly buffer Rank { uint rank[]; };
layout(std430, binding = 2) readonly buffer Offsets { uint offsets[]; };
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
  vec3 p = vec3(points[i].x, points[i].y, points[i].z);
  uint cell = grid_cell(p, pc.cells_per_side, pc.half_extent, pc.inv_cell);
  if (cell == 0xffffffffu) return;
  uint slot = offsets[cell] + rank[i];
  sorted_points[slot].x = p.x;
  sorted_points[slot].y = p.y;
  sorted_points[slot].z = p.z;
}
