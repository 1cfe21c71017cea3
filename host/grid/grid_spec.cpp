// SPDX-License-Identifier: Apache-2.0
#include "host/grid/grid_spec.h"

#include <stdexcept>

namespace vkt::grid {

void GridSpec::validate() const {
  if (!std::isfinite(size_m) || size_m < 10.0f || size_m > 200.0f) {
    throw std::invalid_argument("grid size " + std::to_string(size_m) +
                                " m is outside 10 .. 200 m");
  }
  if (!std::isfinite(cell_m) || cell_m < 0.1f - 1e-6f) {
    throw std::invalid_argument("cell size " + std::to_string(cell_m) + " m is below 0.1 m");
  }
  if (cells_per_side() < 1) throw std::invalid_argument("cell size larger than the grid");
  if (!std::isfinite(ground_window_m) || ground_window_m < 0.0f) {
    throw std::invalid_argument("ground window " + std::to_string(ground_window_m) +
                                " m must be finite and >= 0");
  }
  if (ground_window_cells() > kMaxGroundWindowCells) {
    throw std::invalid_argument("ground window " + std::to_string(ground_window_m) + " m is " +
                                std::to_string(ground_window_cells()) + " cells of " +
                                std::to_string(cell_m) + " m, more than " +
                                std::to_string(kMaxGroundWindowCells));
  }
  if (!(height_cap_m > 0.0f) || (std::isfinite(height_cap_m) && height_cap_m > 4096.0f)) {
    throw std::invalid_argument("height cap " + std::to_string(height_cap_m) +
                                " m must be > 0 (at most 4096 m, or none)");
  }
}

}  // namespace vkt::grid
