// SPDX-License-Identifier: Apache-2.0
// `--backend auto` for pipeline A on a CPU-type Vulkan device (lavapipe): which of
// TerrainClassifier's two paths runs is measured, once per process, on the first scan, because
// the faster one depends on the model (a real-scan model stops after a few sweeps, the
// simulator's runs 100; a user's model brings its own schedule) and on the machine. Both paths
// give identical labels (tests/mrf), so the choice changes only the time, never a result.
//
//   one scan expected:   the CPU path, unmeasured: it has no set-up, while the Vulkan path's
//                        (pipelines, then a warm-up scan through them) already costs about a
//                        scan before the real one starts (perf/results/auto-backend.md);
//   a known number N:    the first scan on the CPU path, timed (t); when N x t is under
//                        kMeasureWorthMs the run stays there unmeasured: Vulkan's set-up (about
//                        a second on lavapipe) could not be repaid. Otherwise, as a stream:
//   a stream (N = 0):    the Vulkan classifier built, timed, and the first scan through both
//                        paths twice, interleaved; Vulkan classifies the rest only where it was
//                        faster by kVulkanMargin, else the CPU path (the other is freed). The
//                        result returned is the chosen path's.
// A GPU (any device not of CPU type) always takes Vulkan, and no context takes the CPU.
#pragma once
#include <memory>
#include <span>
#include <string>

#include "host/mrf/terrain_classifier.h"

namespace vkt::mrf {

// Why one scan takes the CPU path on a CPU-type device (also said by the CLI, which then makes
// no Vulkan context at all).
inline constexpr const char* kOneScanReason =
    "one scan on a CPU-type device: the CPU path has no set-up, Vulkan's (pipelines and a warm-up "
    "scan) costs about a scan before the real one";
// The CPU path's estimated whole run (N x the first scan) below which Vulkan is not measured:
// its set-up and the measurement then cost at most about a tenth of the run.
// VKTERRAIN_AUTO_MEASURE_MS overrides it (0: always measure; the tests use that).
inline constexpr double kMeasureWorthMs = 10000;

// How much faster than the CPU path Vulkan must be on the first scan to be chosen: a fraction
// of the CPU path's time. A near tie goes to the CPU path: on a shared machine one scan's
// timing is off by more than that now and then (perf/results/auto-backend.md: `--model sim`
// once took Vulkan on a first scan within a few per cent, then ran slower), and the CPU path
// holds no device memory and needs no driver threads.
inline constexpr double kVulkanMargin = 0.15;

// Whether the first scan's best times (ms) choose Vulkan: faster than the CPU path by at least
// kVulkanMargin of the CPU path's time.
inline bool vulkan_chosen(double cpu_ms, double vulkan_ms) {
  return vulkan_ms <= (1.0 - kVulkanMargin) * cpu_ms;
}

struct PathChoice {
  std::string choice;  // "vulkan" or "cpu"
  std::string reason;  // one line: why
  bool measured = false;
  double cpu_ms = -1, vulkan_ms = -1, vulkan_setup_ms = -1;  // the first scan's (-1: not run)
};

class AutoPathClassifier {
 public:
  // expected_scans: how many scans the caller will classify (0: unknown, a stream). measure:
  // false where the caller forced the path (--backend vulkan): then ctx decides alone.
  AutoPathClassifier(Context* ctx, const grid::ClassModel& model, const ClassifierOptions& options,
                     size_t expected_scans, bool measure = true);
  ~AutoPathClassifier();

  // As TerrainClassifier::classify; the first call on a CPU-type device decides the path.
  const ScanResult& classify(std::span<const io::Point> points,
                             std::span<const uint16_t> rings = {},
                             size_t own_points = kAllOwnPoints);
  // Settled after the first classify() (before it, on a CPU device: choice "undecided").
  const PathChoice& choice() const { return choice_; }
  // The classifier in use (the chosen one once settled).
  const TerrainClassifier& classifier() const { return *current_; }
  // TerrainClassifier::warm_threads of the classifier in use.
  void warm_threads(std::chrono::microseconds d) { current_->warm_threads(d); }
  // Frees the chosen path's buffers and makes new ones for `options` (bigger scans), same path.
  void rebuild(const ClassifierOptions& options);

 private:
  const ScanResult& measure_first(std::span<const io::Point> points,
                                  std::span<const uint16_t> rings, size_t own_points);

  Context* ctx_;
  grid::ClassModel model_;
  ClassifierOptions options_;
  size_t expected_scans_;
  PathChoice choice_;
  std::unique_ptr<TerrainClassifier> current_;
};

}  // namespace vkt::mrf
