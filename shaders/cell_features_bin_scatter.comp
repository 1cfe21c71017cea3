// SPDX-License-Identifier: Apache-2.0
#version 450
// Binning, step 3 of 3: every binned point is quantised (grid_cell.glsl; the same operations
// as vkt::grid::bin_point: U, V = the position inside the cell in 1/65536 of a cell, Z = z in
// units of 2^-20 m, round half to even) and goes, packed in 64 bits as (U | V << 16) << 32 | Z,
// to slot offs[cell].first + rank, and its quantised remission R to the same slot of rem. The cell is recomputed rather than stored by the count
// pass (on llvmpipe every memory access is a per-lane scalar fetch, arithmetic is cheap). The
// order inside a cell is that of the atomics (not fixed); cell_features sums exact integers,
// so it does not matter.
//
// cell_features_bin_scatter_i32, for devices without shaderInt64 (cell_features_i32 reads its
// output): the same slots and the same bytes, each point written as uvec2(Z, U | V << 16), i.e.
// the little-endian words of the 64-bit (U | V << 16) << 32 | Z.
// vkt-shader-variant cell_features_bin_scatter_i32 -DVKT_INT32_PAIRS
#extension GL_GOOGLE_include_directive : require
#ifndef VKT_INT32_PAIRS
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#endif
#include "common.glsl"
#include "grid_cell.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Rank { uint rank[]; };
layout(std430, binding = 2) readonly buffer Offsets { uvec2 offs[]; };
#ifdef VKT_INT32_PAIRS
layout(std430, binding = 3) writeonly buffer Sorted { uvec2 sorted_points[]; };
#else
layout(std430, binding = 3) writeonly buffer Sorted { uint64_t sorted_points[]; };
#endif
layout(std430, binding = 4) writeonly buffer Rem { uint rem[]; };  // beside each slot: R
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
  uint slot = offs[cell].x + rank[i];
#ifdef VKT_INT32_PAIRS
  sorted_points[slot] = uvec2(uint(Z), U | (V << 16));
#else
  sorted_points[slot] = (uint64_t(U | (V << 16)) << 32) | uint64_t(uint(Z));
#endif
  // The remission quantised as vkt::grid::quantise_remission: NaN as 0, clamped to [0, 1], then
  // round(255 r) half to even (one correctly rounded product, then roundEven).
  float r = points[i].w;
  r = isnan(r) ? 0.0 : clamp(r, 0.0, 1.0);
  rem[slot] = uint(roundEven(r * 255.0));
}
