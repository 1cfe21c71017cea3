// SPDX-License-Identifier: Apache-2.0
// Shared by the cell_features* passes: F, the number of features per cell (kCellFeatureCount,
// the rows of host/grid/cell_feature_table.h), is specialization constant 3, set by
// CellFeaturePass; cell c's feature k is features[c * F + k]. The default 0 is never used: a pass
// made without it would write every cell's features over cell 0's (and the tests would say so).
#ifndef VKT_CELL_FEATURE_COUNT_GLSL
#define VKT_CELL_FEATURE_COUNT_GLSL
layout(constant_id = 3) const uint F = 0u;
#endif
