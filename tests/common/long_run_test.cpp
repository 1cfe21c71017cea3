// SPDX-License-Identifier: Apache-2.0
// tune_heap_for_long_run(): after it, a block at or above the threshold is mmapped even once a
// larger mmapped block has been freed (glibc's default would raise the threshold past it and
// take the block from the heap, where a soak's heap fragments: perf/results/soak.md).
#include "host/common/long_run.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace vkt {
namespace {

TEST(LongRun, BigBlocksStayMmappedAfterALargerOneIsFreed) {
#if !defined(__GLIBC__)
  GTEST_SKIP() << "not glibc: tune_heap_for_long_run() does nothing";
#else
  const bool set = tune_heap_for_long_run();
  if (!set && !std::getenv("MALLOC_MMAP_THRESHOLD_"))
    GTEST_SKIP() << "a sanitizer's allocator: tune_heap_for_long_run() does nothing";
  EXPECT_TRUE(tune_heap_for_long_run() == set) << "a second call differs";
  // A 4 MB block (mmapped), freed: glibc's dynamic threshold would now be 4 MB.
  void* big = std::malloc(4 << 20);
  ASSERT_NE(big, nullptr);
  std::memset(big, 1, 4 << 20);
  std::free(big);
  const size_t before = mallinfo2().hblks;
  // Blocks of 1 MB and of twice the threshold: each in its own mapping while held.
  for (size_t bytes : {size_t(1) << 20, 2 * kLongRunMmapThreshold}) {
    void* p = std::malloc(bytes);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(mallinfo2().hblks, before + 1) << bytes << " bytes came from the heap";
    std::free(p);
    EXPECT_EQ(mallinfo2().hblks, before) << bytes << " bytes: their mapping was kept";
  }
  // A small block still comes from the heap.
  void* small = std::malloc(1024);
  EXPECT_EQ(mallinfo2().hblks, before);
  std::free(small);
#endif
}

}  // namespace
}  // namespace vkt
