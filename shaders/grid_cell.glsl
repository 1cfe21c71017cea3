// SPDX-License-Identifier: Apache-2.0
// The cell of a point in the sensor-centred grid, or 0xffffffff when it is outside the grid or
// not finite (the same float operations as vkt::grid::cell_index and bin_point in
// host/grid), and its position inside the cell: frac = (u - row, v - col) in [0, 1), exact
// (Sterbenz). Used by bin_points_count and bin_points_scatter.
#ifndef VKT_GRID_CELL_GLSL
#define VKT_GRID_CELL_GLSL
uint grid_cell_frac(vec3 p, uint cells_per_side, float half_extent, float inv_cell, out vec2 frac) {
  frac = vec2(0.0);
  if (isnan(p.x) || isinf(p.x) || isnan(p.y) || isinf(p.y) || isnan(p.z) || isinf(p.z)) return 0xffffffffu;
  precise float u = (half_extent - p.x) * inv_cell;
  precise float v = (half_extent - p.y) * inv_cell;
  float n = float(cells_per_side);
  if (!(u >= 0.0 && u < n && v >= 0.0 && v < n)) return 0xffffffffu;
  uint row = uint(u), col = uint(v);
  if (row >= cells_per_side || col >= cells_per_side) return 0xffffffffu;
  precise float fu = u - float(row), fv = v - float(col);
  frac = vec2(fu, fv);
  return row * cells_per_side + col;
}
#endif
