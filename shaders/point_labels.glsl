// SPDX-License-Identifier: Apache-2.0
// Shared by the per-point label passes (host/mrf/point_labels.h): the push constants and a
// point's cell and quantised z, the same operations as bin_point (host/grid/cell_features.cpp).
#ifndef VKT_POINT_LABELS_GLSL
#define VKT_POINT_LABELS_GLSL
#include "grid_cell.glsl"

const int kNoPoint = 0x7fffffff;  // a cell's Zmin before any point

layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
  int window;    // r of the ground-level window, cells
  int ground;    // bands in 2^-20 m: road/rough cells' ground band
  int foot;      // obstacle/unknown cells' ground band
  int overhead;  // overhead above this
  int surface;   // R of the surface window of obstacle/unknown cells, cells
  int tolerance; // an obstacle/unknown cell's Zmin at most this above S is its ground level
} pc;

// The point's cell, or 0xffffffff outside the grid or its vertical extent (|z| >= 2048 m).
uint point_cell(vec3 p, out int z) {
  vec2 frac;
  uint cell = grid_cell_frac(p, pc.cells_per_side, pc.half_extent, pc.inv_cell, frac);
  z = 0;
  if (cell == 0xffffffffu || !(abs(p.z) < 2048.0)) return 0xffffffffu;
  precise float s = p.z * 1048576.0;  // exact: a power of two
  z = int(roundEven(s));
  return cell;
}
#endif
