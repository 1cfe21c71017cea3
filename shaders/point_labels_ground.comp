// SPDX-License-Identifier: Apache-2.0
#version 450
// Per-point labels, step 2 of 3: per cell the ground level G (the lowest Zmin of the road and
// rough cells of the window, or the cell's own Zmin when lower) and whether the window has a
// road or rough cell (the ground reference): ground[2c] = G, ground[2c + 1] = 0 or 1.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "point_labels.glsl"

layout(std430, binding = 0) readonly buffer CellMin { int cell_min[]; };
layout(std430, binding = 1) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 2) writeonly buffer Ground { int ground[]; };

void main() {
  int n = int(pc.cells_per_side);
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (row >= n || col >= n) return;
  int level = kNoPoint;
  int reference = 0;
  for (int i = max(0, row - pc.window); i <= min(n - 1, row + pc.window); ++i)
    for (int j = max(0, col - pc.window); j <= min(n - 1, col + pc.window); ++j) {
      int k = i * n + j;
      int z = cell_min[k];
      if ((labels[k] & 3u) > 1u || z == kNoPoint) continue;
      reference = 1;
      level = min(level, z);
    }
  int c = row * n + col;
  ground[2 * c] = min(level, cell_min[c]);
  ground[2 * c + 1] = reference;
}
