#version 450
// The neighbourhood features of one occupied cell per invocation (2-D dispatch, x = column,
// y = row; the features of empty cells are left at the zeros the pass filled in):
//   5 max_step: the largest |mean_height difference| to an occupied 8-neighbour (0 without
//     one). Taken as max(hi - h, h - lo), hi and lo the largest and smallest mean over the
//     occupied cells of the 3 x 3 block (the cell itself included, which adds |h - h| = 0):
//     float subtraction is monotonic, so this is exactly the CPU's maximum of |mean - h|.
//   6 height_above_ground: the cell's max z - the lowest min z over the occupied cells of the
//     (2R+1) x (2R+1) window centred on it (R = pc.ground_r), cells outside the grid left out.
// Reads the per-cell (min z, mean, max z, -) that cell_features writes (+inf everywhere for an
// empty cell, so empty cells need no test in the window). Same results as add_neighbourhood
// in host/grid/cell_features.cpp (exact: min, max and one subtraction). A direct loop over the
// window: on llvmpipe every memory access costs about the same and only a quarter of the
// cells of a scan are occupied, so this reads less than a shared-memory tile of all cells.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint F = 7;
layout(std430, binding = 0) writeonly buffer Features { float features[]; };
layout(std430, binding = 1) readonly buffer Extent { vec4 ext[]; };  // min z, mean, max z, -
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  uint pad0, pad1;
} pc;

void main() {
  const float inf = uintBitsToFloat(0x7f800000u);
  int n = int(pc.cells_per_side), R = pc.ground_r;
  int col = int(gl_GlobalInvocationID.x), row = int(gl_GlobalInvocationID.y);
  if (col >= n || row >= n) return;
  int cell = row * n + col;
  float zmin = ext[cell].x;
  if (zmin == inf) return;  // empty
  float h = ext[cell].y, lo = h, hi = h;
  int r0 = max(row - 1, 0), r1 = min(row + 1, n - 1), c0 = max(col - 1, 0), c1 = min(col + 1, n - 1);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) {
      float m = ext[r * n + c].y;
      if (m != inf) {
        lo = min(lo, m);
        hi = max(hi, m);
      }
    }
  }
  float ground = zmin;
  r0 = max(row - R, 0), r1 = min(row + R, n - 1), c0 = max(col - R, 0), c1 = min(col + R, n - 1);
  for (int r = r0; r <= r1; ++r) {
    for (int c = c0; c <= c1; ++c) ground = min(ground, ext[r * n + c].x);
  }
  uint base = uint(cell) * F;
  features[base + 5] = max(hi - h, h - lo);
  features[base + 6] = ext[cell].z - ground;
}
