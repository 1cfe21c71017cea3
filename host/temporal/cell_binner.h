// SPDX-License-Identifier: Apache-2.0
// grid::cell_index with the grid's constants computed once: the same float operations in the same
// order, so the same cell for every point (tests/temporal: SensorCellBinner.MatchesCellIndex).
// grid::cell_index recomputes cells_per_side() (an lround) twice a call; the fusion bins every
// scan point and every stored point a frame, where that showed in perf (host/temporal/README.md).
#pragma once
#include <cmath>
#include <cstdint>

#include "host/grid/grid_spec.h"

namespace vkt::temporal {

struct SensorCellBinner {
  explicit SensorCellBinner(const grid::GridSpec& g)
      : n(g.cells_per_side()), half(g.half_extent()), inv(g.inv_cell()) {}
  // Linear cell index row * n + col, or -1 outside the grid or for a point that is not finite.
  int64_t index(float x, float y) const {
    if (!std::isfinite(x) || !std::isfinite(y)) return -1;
    const float u = (half - x) * inv, v = (half - y) * inv;
    if (!(u >= 0.0f && u < float(n) && v >= 0.0f && v < float(n))) return -1;
    const int row = int(u), col = int(v);
    if (row >= n || col >= n) return -1;
    return int64_t(row) * n + col;
  }
  int n;
  float half, inv;
};

}  // namespace vkt::temporal
