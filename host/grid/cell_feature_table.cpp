// SPDX-License-Identifier: Apache-2.0
#include "host/grid/cell_feature_table.h"

namespace vkt::grid {

std::vector<std::string> cell_feature_names() {
  std::vector<std::string> names;
  for (const auto& f : kCellFeatureTable) names.emplace_back(f.name);
  return names;
}

int cell_feature_index(const std::string& name) {
  for (size_t k = 0; k < kCellFeatureTable.size(); ++k)
    if (name == kCellFeatureTable[k].name) return int(k);
  return -1;
}

const CellFeatureInfo* find_cell_feature(const std::string& name) {
  const int k = cell_feature_index(name);
  return k < 0 ? nullptr : &kCellFeatureTable[size_t(k)];
}

}  // namespace vkt::grid
