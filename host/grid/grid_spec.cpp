#include "host/grid/grid_spec.h"

#include <stdexcept>

namespace vkt::grid {

void GridSpec::validate() const {
  if (!std::isfinite(size_m) || size_m < 10.0f || size_m > 200.0f) {
    throw std::invalid_argument("grid size " + std::to_string(size_m) + " m is outside 10 .. 200 m");
  }
  if (!std::isfinite(cell_m) || cell_m < 0.1f - 1e-6f) {
    throw std::invalid_argument("cell size " + std::to_string(cell_m) + " m is below 0.1 m");
  }
  if (cells_per_side() < 1) throw std::invalid_argument("cell size larger than the grid");
}

}  // namespace vkt::grid
