#version 450
// Binning, step 1 of 3: integer atomic counts per cell (cell from grid_cell.glsl, mirroring
// vkt::grid::cell_index). The value the atomic returns is the point's rank in its cell; it is
// kept (rank[i]) so that the scatter needs no second atomic. Dropped points are not counted
// here: the host takes points - offsets[cells] after the scan.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grid_cell.glsl"

struct Point { float x, y, z, intensity; };
layout(std430, binding = 0) readonly buffer Points { Point points[]; };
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
  uint cell = grid_cell(vec3(points[i].x, points[i].y, points[i].z), pc.cells_per_side, pc.half_extent, pc.inv_cell);
  if (cell != 0xffffffffu) rank[i] = atomicAdd(counts[cell], 1u);
}
