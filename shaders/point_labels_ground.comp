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
// The workgroup's 8 x 8 cells and a halo of max(window, surface) cells (window <= 24): its
// road/rough cells' Zmin, kNoPoint for other cells and outside the grid, read once into shared
// memory (every cell's windows read it 9 + 2 x 25 times: on lavapipe the global loads were
// nearly all of this pass's time). A cell outside the grid adds nothing to a window, as the
// CPU reference's clamped loops leave it out.
const int kMaxSide = 8 + 2 * 24;
shared int tile[kMaxSide * kMaxSide];

int window_min(int side, int lr, int lc, int r) {
  int m = kNoPoint;
  for (int i = -r; i <= r; ++i)
    for (int j = -r; j <= r; ++j) m = min(m, tile[(lr + i) * side + lc + j]);
  return m;
}

// The mean Zmin of the window's ground cells as lowest + floor(mean difference).
int surface_mean(int side, int lr, int lc, int r) {
  int low = window_min(side, lr, lc, r);
  if (low == kNoPoint) return kNoPoint;
  uint sum = 0u, count = 0u;
  for (int i = -r; i <= r; ++i)
    for (int j = -r; j <= r; ++j) {
      int z = tile[(lr + i) * side + lc + j];
      if (z == kNoPoint) continue;
      sum += min(uint(z - low), kMaxSurfaceDiff);  // exact mod 2^32: z in +-2^31
      ++count;
    }
  return low + int(sum / count);
}

void load_tile(int n, int halo, int side) {
  int row0 = int(gl_WorkGroupID.y) * 8 - halo, col0 = int(gl_WorkGroupID.x) * 8 - halo;
  for (int t = int(gl_LocalInvocationIndex); t < side * side; t += 64) {
    int row = row0 + t / side, col = col0 + t % side;
    int z = kNoPoint;
    if (row >= 0 && row < n && col >= 0 && col < n) {
      int k = row * n + col;
      if ((labels[k] & 3u) <= 1u) z = cell_min[k];
    }
    tile[t] = z;
  }
  barrier();
}

void main() {
  int n = int(pc.cells_per_side);
  int halo = max(pc.window, pc.surface), side = 8 + 2 * halo;
  load_tile(n, halo, side);  // every invocation, before any returns
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (row >= n || col >= n) return;
  int lr = int(gl_LocalInvocationID.y) + halo, lc = int(gl_LocalInvocationID.x) + halo;
  int c = row * n + col;
  int own = cell_min[c];
  int level = own, reference = 0;
  if ((labels[c] & 3u) <= 1u) {
    level = min(window_min(side, lr, lc, pc.window), own);
    reference = level != kNoPoint ? 1 : 0;
  } else {
    int s = surface_mean(side, lr, lc, pc.surface);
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
