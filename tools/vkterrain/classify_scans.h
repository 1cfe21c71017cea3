// SPDX-License-Identifier: Apache-2.0
// `vkterrain classify` on many scans: one classifier, built once, streams every scan through
// it (the set-up costs ten scans' work: pipelines, buffers and lavapipe's shader compiles).
//   SCAN arguments: host/io/scan_list.h (files as given; a directory's .bin, .pcd and .npy
//   files sorted by name; a SemanticKITTI sequence folder's velodyne/*.bin).
//   Outputs: DIR/<stem>/labels.npy, labels.png, map.pgm, map.yaml, each written under a
//   temporary name and renamed (host/mrf/atomic_outputs.h), so a killed run leaves no partial
//   file. A bad scan is reported by name ("vkterrain: error: <file>: <fault>"), skipped, and
//   makes the run exit 1 at the end; the other scans' outputs are complete. An output that cannot
//   be written (a full disk: io::WriteError) stops the run at once with that one line, leaving
//   the scans before it complete and nothing of its own.
//   SIGINT or SIGTERM: the scan in hand is finished or left untouched (never half-written), the
//   summary says what was done (--json: interrupted, not_done) and the run exits 128 + the signal
//   (130, 143: main.cpp catches Interrupted). --resume skips the scans whose DIR/<stem>/ holds
//   every output this command writes (labels.npy is renamed last) and clears a killed run's
//   .tmp- directories; it trusts that the earlier run was the same command (model, options).
//   On a terminal a progress line (scans/s, ETA); at the end one summary of throughput and
//   per-scan latency (with --json: one object holding the same, per-scan p99 included, and the
//   resident memory every 100 scans, resident_kb: what perf/soak.sh watches over 10,000).
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include "host/grid/class_model.h"
#include "host/io/scan_list.h"
#include "host/mrf/terrain_classifier.h"
#include "host/temporal/label_carry.h"
#include "host/temporal/temporal_fusion.h"
#include "tools/vkterrain/cli_common.h"
#include "tools/vkterrain/sensor_flags.h"

namespace vkt::cli {

using io::ScanJob;

// io::expand_scans (host/io/scan_list.h), its faults as CLI::ValidationError (exit 2): a
// missing path, a directory without scans, two scans with the same stem.
std::vector<ScanJob> expand_scans(const std::vector<std::string>& args);

// classify --temporal (host/temporal/README.md): each scan classified with the points of the
// scans before it, fused through the poses (a sequence folder's, or --poses FILE's); --map-out
// DIR also writes the drive's map in the world frame (host/temporal/drive_map.h).
struct TemporalRun {
  bool on = false;
  std::string poses;      // --poses FILE (sensor-to-world); empty: the sequence folders' own
  std::string map_out;    // --map-out DIR; empty: none
  std::string fused_out;  // --fused-out DIR: each scan's fused point list, DIR/<stem>/scan.bin
  std::string odom_frame = "odom";  // --odom-frame: a bag's poses, this frame -> the cloud's
  temporal::TemporalOptions options;
  bool carry_labels = false;  // --carry-labels: the previous labels as a prior (label_carry.h)
  temporal::LabelCarryOptions carry;
  // --own-model NAME|FILE: the cells with --own-min own returns or more are scored by this
  // model (ClassifierOptions::own_cell_model), on their own points' features with --own-features.
  std::string own_model;
  int own_min = 4;
  bool own_features = false;
};

// The run stopped on SIGINT or SIGTERM after writing its summary; what() says what was done.
struct Interrupted : std::runtime_error {
  Interrupted(int signal, const std::string& what);
  int signal;
};

// Runs every job through one classifier made from `options` (max_points grows, once, when a
// scan needs it) and writes DIR/<stem>/. Throws std::runtime_error after the summary when a
// scan failed; a Vulkan failure stops the run at once. --json's `sensors` counts the scans by the
// sensor given or detected (sensor_flags.h). With options.point_labels each DIR/<stem>/ gets
// point_labels.npy, with layers the cell layers (host/mrf/outputs.h). Throws Interrupted on
// SIGINT / SIGTERM; resume: skip the scans whose outputs are complete.
void classify_scans(Session& session, const grid::ClassModel& model, mrf::ClassifierOptions options,
                    const std::vector<ScanJob>& jobs, const std::string& out,
                    const SensorFlags& sensor = {}, bool layers = false,
                    const TemporalRun& drive = {}, bool resume = false);

}  // namespace vkt::cli
