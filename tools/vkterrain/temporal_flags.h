// SPDX-License-Identifier: Apache-2.0
// The flags of terrain over a drive (host/temporal/README.md), on `classify` and `bench scans`:
//   --temporal            fuse each scan with the earlier scans' points through the poses
//   --poses FILE          one row-major 3 x 4 sensor-to-world pose a line (default: a sequence
//                         folder's poses.txt + calib.txt)
//   --temporal-max-age N, --temporal-fill-below N, --temporal-fill-in world|sensor|both,
//   --temporal-points N, --no-carve
//                         the store's decay and fill rule (host/temporal/temporal_fusion.h)
//   --carry-labels, --carry-strong N, --carry-max-age N, --carry-rule any|drivable-first
//                         the previous labels as a prior (host/temporal/label_carry.h)
//   --map-out DIR         (classify only) the drive's map in the world frame (with --layers,
//                         its cell layers too)
//   --fused-out DIR       (classify only) each scan's fused classifier input, for training
#pragma once
#include <CLI/CLI.hpp>

#include "tools/vkterrain/classify_scans.h"

namespace vkt::cli {

void add_temporal_flags(CLI::App* app, TemporalRun& run, bool map_out = true);

}  // namespace vkt::cli
