#version 450
// Binning, step 3 of 3: every binned point goes, packed in 64 bits ((U | V << 16) << 32 | Z,
// from bin_points_count), to slot offs[cell].first + rank. The order inside a cell is that of
// the atomics (not fixed); cell_features sums exact integers, so it does not matter.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Binned { uvec4 binned[]; };
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Sorted { uint64_t sorted_points[]; };
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.points) return;
  uvec4 b = binned[i];
  if (b.x == 0xffffffffu) return;
  sorted_points[offs[b.x].x + b.y] = (uint64_t(b.z) << 32) | uint64_t(b.w);
}
