// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/temporal_flags.h"

namespace vkt::cli {

void add_temporal_flags(CLI::App* app, TemporalRun& run, bool map_out) {
  temporal::TemporalOptions& o = run.options;
  app->add_flag("--temporal", run.on,
                "terrain over a drive: classify each scan with the points of the scans before "
                "it, moved by the poses (host/temporal/README.md); scans in order");
  app->add_option("--poses", run.poses,
                  "with --temporal: one row-major 3 x 4 sensor-to-world pose a line, one a scan "
                  "(default: each sequence folder's poses.txt, camera frame, through calib.txt's "
                  "Tr:)");
  if (map_out)
    app->add_option("--map-out", run.map_out,
                    "with --temporal: also write the drive's map in the world frame (labels.npy, "
                    "labels.png, map.pgm, map.yaml) into this directory");
  app->add_option("--temporal-max-age", o.max_age, "with --temporal: frames a point is kept")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  app->add_option("--temporal-fill-below", o.fill_below,
                  "with --temporal: earlier points go only into world cells where the scan has "
                  "fewer returns than this")
      ->check(CLI::Range(1, 65535))
      ->capture_default_str();
  app->add_option("--temporal-points", o.points_per_cell,
                  "with --temporal: points kept per world cell")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  app->add_flag(
      "--no-carve", [&o](int64_t) { o.carve = false; },
      "with --temporal: keep stored points the scan's beams pass through (for "
      "comparison: moving objects then leave trails until they age out)");
}

}  // namespace vkt::cli
