// SPDX-License-Identifier: Apache-2.0
#version 450
// The first, separable half of the height_above_ground window (cell_features_step does the
// second): per cell the lowest min Z (ext.x, INT_MAX for an empty cell) over columns
// col-R..col+R of its row, cells outside the grid left out. 2-D dispatch, x = column.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Ext { ivec4 ext[]; };
layout(std430, binding = 1) writeonly buffer RowMin { int rowmin[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  uint pad0, pad1;
} pc;

void main() {
  int n = int(pc.cells_per_side), R = pc.ground_r;
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (col >= n || row >= n) return;
  int m = 0x7fffffff;
  for (int d = -R; d <= R; ++d) m = min(m, ext[row * n + clamp(col + d, 0, n - 1)].x);  // clamped: a cell of the window
  rowmin[row * n + col] = m;
}
