// The cell of a point in the sensor-centred grid, or 0xffffffff when it is outside the grid or
// not finite: the same float operations as vkt::grid::cell_index (host/grid/grid_spec.h).
// Shared by bin_points_count and bin_points_scatter (which recomputes it instead of storing it).
#ifndef VKT_GRID_CELL_GLSL
#define VKT_GRID_CELL_GLSL
uint grid_cell(vec3 p, uint cells_per_side, float half_extent, float inv_cell) {
  if (isnan(p.x) || isinf(p.x) || isnan(p.y) || isinf(p.y) || isnan(p.z) || isinf(p.z)) return 0xffffffffu;
  precise float u = (half_extent - p.x) * inv_cell;
  precise float v = (half_extent - p.y) * inv_cell;
  float n = float(cells_per_side);
  if (!(u >= 0.0 && u < n && v >= 0.0 && v < n)) return 0xffffffffu;
  uint row = uint(u), col = uint(v);
  if (row >= cells_per_side || col >= cells_per_side) return 0xffffffffu;
  return row * cells_per_side + col;
}
#endif
