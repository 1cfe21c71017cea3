// SPDX-License-Identifier: Apache-2.0
// The heap of a process that classifies for hours (issue 30's soak). glibc's malloc raises its
// mmap threshold to the size of any mmapped block that is freed (up to 32 MB), so after the
// first frame the large per-frame blocks (point buffers, labels, lavapipe's staging copies) come
// from the heap instead of mmap; the heap then fragments around the long-lived set-up blocks and
// now and then grows by a megabyte that stays free (perf/results/soak.md: +1 MB steps at frames
// 400 and 1,000, heap in use flat). A fixed threshold keeps every block >= kLongRunMmapThreshold
// in its own mapping, returned to the system when freed, and resident memory flat.
#pragma once
#include <cstddef>

namespace vkt {

inline constexpr std::size_t kLongRunMmapThreshold = 128 * 1024;  // glibc's own starting value

// Fixes glibc's mmap threshold at kLongRunMmapThreshold (which also stops its dynamic raising of
// the trim threshold) for the rest of the process. Called by the long-running entry points: the
// many-scan CLI, the Python TerrainClassifier, the ROS node. Does nothing where the user set
// MALLOC_MMAP_THRESHOLD_ (theirs wins), under a sanitizer (its own allocator) or without glibc.
// Returns whether it set the threshold. Safe to call more than once.
bool tune_heap_for_long_run();

}  // namespace vkt
