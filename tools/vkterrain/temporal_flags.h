// SPDX-License-Identifier: Apache-2.0
// The flags of terrain over a drive (host/temporal/README.md), on `classify` and `bench scans`:
//   --temporal            fuse each scan with the earlier scans' points through the poses
//   --poses FILE          one row-major 3 x 4 sensor-to-world pose a line (default: a sequence
//                         folder's poses.txt + calib.txt)
//   --temporal-max-age N, --temporal-fill-below N, --temporal-fill-in world|sensor|both,
//   --temporal-points N, --temporal-range M, --no-carve
//                         the store's decay and fill rule (host/temporal/temporal_fusion.h)
//   --carry-labels, --carry-strong N, --carry-max-age N, --carry-rule any|drivable-first
//                         the previous labels as a prior (host/temporal/label_carry.h)
//   --own-model NAME|FILE, --own-min N, --own-features
//                         two class models: cells with N own returns or more scored by this
//                         one (host/temporal/README.md "Two class models")
//   --map-out DIR         (classify only) the drive's map in the world frame (with --layers,
//                         its cell layers too)
//   --fused-out DIR       (classify only) each scan's fused classifier input, for training
#pragma once
#include <CLI/CLI.hpp>

#include "host/mrf/terrain_classifier.h"
#include "tools/vkterrain/classify_scans.h"

namespace vkt::cli {

void add_temporal_flags(CLI::App* app, TemporalRun& run, bool map_out = true);
// --own-model into the classifier's options (with --temporal only; throws CLI::ValidationError
// for --own-model without --temporal or a model that cannot be read).
void apply_own_model(const TemporalRun& run, mrf::ClassifierOptions& options);

}  // namespace vkt::cli
