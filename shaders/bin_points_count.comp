#version 450
// Binning, step 1 of 3: the cell of every point (or 0xffffffff when it is outside the grid or
// not finite) and integer atomic counts per cell. Mirrors vkt::grid::cell_index (grid_spec.h).
// Dropped points are not counted here (one shared counter would serialise the atomics): the
// host takes points - offsets[cells] after the scan.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

struct Point { float x, y, z, intensity; };
layout(std430, binding = 0) readonly buffer Points { Point points[]; };
layout(std430, binding = 1) writeonly buffer CellOf { uint cell_of[]; };
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

bool finite(float v) { return !isnan(v) && !isinf(v); }

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.points) return;
  Point p = points[i];
  uint cell = 0xffffffffu;
  if (finite(p.x) && finite(p.y) && finite(p.z)) {
    precise float u = (pc.half_extent - p.x) * pc.inv_cell;
    precise float v = (pc.half_extent - p.y) * pc.inv_cell;
    float n = float(pc.cells_per_side);
    if (u >= 0.0 && u < n && v >= 0.0 && v < n) {
      uint row = uint(u), col = uint(v);
      if (row < pc.cells_per_side && col < pc.cells_per_side) cell = row * pc.cells_per_side + col;
    }
  }
  cell_of[i] = cell;
  if (cell != 0xffffffffu) atomicAdd(counts[cell], 1u);
}
