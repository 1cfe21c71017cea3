#version 450
// Binning, step 1 of 3: per point its cell and quantised coordinates (grid_cell.glsl, the same
// operations as vkt::grid::bin_point), and an integer atomic count per cell whose returned
// value is the point's rank in its cell. Writes binned[i] = (cell or 0xffffffff when dropped,
// rank, U | V << 16, Z). U, V: the position inside the cell in 1/65536 of a cell; Z: z in
// units of 2^-20 m (round half to even); |z| >= 2048 m is dropped (Z fits 32 bits).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grid_cell.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) writeonly buffer Binned { uvec4 binned[]; };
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
  vec4 q = points[i];  // one vector load: on llvmpipe one loop over the lanes, not three
  vec2 frac;
  uint cell = grid_cell_frac(q.xyz, pc.cells_per_side, pc.half_extent, pc.inv_cell, frac);
  if (!(abs(q.z) < 2048.0)) cell = 0xffffffffu;
  uint U = uint(frac.x * 65536.0), V = uint(frac.y * 65536.0);
  int Z = int(roundEven(q.z * 1048576.0));
  uint rank = 0u;
  if (cell != 0xffffffffu) rank = atomicAdd(counts[cell], 1u);
  binned[i] = uvec4(cell, rank, U | (V << 16), uint(Z));
}
