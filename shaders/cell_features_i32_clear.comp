// SPDX-License-Identifier: Apache-2.0
#version 450
// The int32-pair path (MomentPath::Int32Pairs): the empty cells' values, every cell (2-D
// dispatch, x = column, y = row): features all 0 and ext = (INT_MAX, INT_MIN, +inf, 0) where a
// cell has no point. The occupied cells (listed by cell_features_bin_scan_i32) get theirs from
// cell_features_i32 and cell_features_step_i32, which run over the list only: the empty cells,
// most of a 200 x 200 grid, cost no soft-double operation.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "cell_feature_count.glsl"

layout(std430, binding = 0) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 1) writeonly buffer Features { float features[]; };
layout(std430, binding = 2) writeonly buffer Ext { ivec4 ext[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  float cell_m;
  float ridge;
  uint cap, remission, pad0, pad1;  // CellFeaturePush (used by cell_features)
} pc;

void main() {
  uint col = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y;
  uint n_side = pc.cells_per_side;
  if (col >= n_side || row >= n_side) return;
  uint cell = row * n_side + col;
  if (offs[cell].y != 0u) return;
  uint base = cell * F;
  for (uint k = 0u; k < F; ++k) features[base + k] = 0.0;
  ext[cell] = ivec4(0x7fffffff, -0x7fffffff - 1, floatBitsToInt(uintBitsToFloat(0x7f800000u)), 0);
}
