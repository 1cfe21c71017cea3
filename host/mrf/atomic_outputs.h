// SPDX-License-Identifier: Apache-2.0
// write_label_outputs (outputs.h) without partial files: the four files are written into a
// temporary directory inside `dir` (.tmp-<host>-<pid>-<n>, the same filesystem) and renamed
// into place one by one, labels.npy last, so that a reader that sees labels.npy sees every
// file complete. A process killed in the middle (a Dask worker, Ctrl-C) leaves at most the
// hidden temporary directory, never a truncated labels.npy; remove_stale_temporaries() clears
// those. Used by `vkterrain classify` on many scans and by the Python batch runner, so that a
// retried task rewrites the same bytes rather than adding to them.
#pragma once
#include <string>

#include "host/mrf/outputs.h"

namespace vkt::mrf {

// point_labels, when not empty: also point_labels.npy (uint8, one per input point), renamed
// into place before labels.npy.
OutputPaths write_label_outputs_atomic(const std::string& dir, std::span<const uint8_t> labels,
                                       int rows, int cols, float cell_m,
                                       std::span<const uint8_t> point_labels = {},
                                       const CellLayers* layers = nullptr);

// Removes the .tmp-* directories a killed writer left in `dir`; returns how many.
size_t remove_stale_temporaries(const std::string& dir);

}  // namespace vkt::mrf
