// SPDX-License-Identifier: Apache-2.0
#version 450
// Per-point labels, step 2 of 3: per cell the ground level G and whether it has a ground
// reference (host/mrf/point_labels.h): ground[2c] = G, ground[2c + 1] = 0 or 1. Road/rough
// cell: the lowest Zmin of the window's road/rough cells, or its own when lower. Obstacle or
// unknown cell: its own Zmin when at most `tolerance` above the surface S (the mean Zmin of the
// surface window's road/rough cells), else S; no road/rough cell there: its own Zmin, no
// reference. Integer arithmetic only, in the CPU reference's order: the same G everywhere.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "point_labels.glsl"

layout(std430, binding = 0) readonly buffer CellMin { int cell_min[]; };
layout(std430, binding = 1) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 2) writeonly buffer Ground { int ground[]; };

const uint kMaxSurfaceDiff = 1u << 24;  // differences clamped: 81 of them fit 32 bits

bool ground_cell(int k) { return (labels[k] & 3u) <= 1u && cell_min[k] != kNoPoint; }

int window_min(int n, int row, int col, int r) {
  int m = kNoPoint;
  for (int i = max(0, row - r); i <= min(n - 1, row + r); ++i)
    for (int j = max(0, col - r); j <= min(n - 1, col + r); ++j)
      if (ground_cell(i * n + j)) m = min(m, cell_min[i * n + j]);
  return m;
}

// The mean Zmin of the window's ground cells as lowest + floor(mean difference).
int surface_mean(int n, int row, int col, int r) {
  int low = window_min(n, row, col, r);
  if (low == kNoPoint) return kNoPoint;
  uint sum = 0u, count = 0u;
  for (int i = max(0, row - r); i <= min(n - 1, row + r); ++i)
    for (int j = max(0, col - r); j <= min(n - 1, col + r); ++j) {
      int k = i * n + j;
      if (!ground_cell(k)) continue;
      sum += min(uint(cell_min[k] - low), kMaxSurfaceDiff);  // exact mod 2^32: z in +-2^31
      ++count;
    }
  return low + int(sum / count);
}

void main() {
  int n = int(pc.cells_per_side);
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (row >= n || col >= n) return;
  int c = row * n + col;
  int own = cell_min[c];
  int level = own, reference = 0;
  if ((labels[c] & 3u) <= 1u) {
    level = min(window_min(n, row, col, pc.window), own);
    reference = level != kNoPoint ? 1 : 0;
  } else {
    int s = surface_mean(n, row, col, pc.surface);
    if (s != kNoPoint) {
      // own - s <= tolerance without overflow (own may be kNoPoint, s as low as -2^31)
      bool foot = own <= s || uint(own - s) <= uint(pc.tolerance);
      level = foot ? own : s;
      reference = 1;
    }
  }
  ground[2 * c] = level;
  ground[2 * c + 1] = reference;
}
