#version 450
// cell_features_bin_scatter for devices without shaderInt64 (cell_features_i32 reads its output):
// the same slots and the same bytes, each point written as uvec2(Z, U | V << 16), i.e. the
// little-endian words of the 64-bit (U | V << 16) << 32 | Z that cell_features_bin_scatter writes.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "grid_cell.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Rank { uint rank[]; };
layout(std430, binding = 2) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 3) writeonly buffer Sorted { uvec2 sorted_points[]; };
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
  if (cell == 0xffffffffu || !(abs(q.z) < 2048.0)) return;
  uint U = uint(frac.x * 65536.0), V = uint(frac.y * 65536.0);
  int Z = int(roundEven(q.z * 1048576.0));
  sorted_points[offs[cell].x + rank[i]] = uvec2(uint(Z), U | (V << 16));
}
