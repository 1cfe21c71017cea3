// SPDX-License-Identifier: Apache-2.0
// `--backend auto`'s decision on the first scan's two timings (host/mrf/auto_path.h): Vulkan
// only where it beat the CPU path by kVulkanMargin; a near tie, and any scan where the CPU path
// was faster, stays on the CPU path.
#include "host/mrf/auto_path.h"

#include <gtest/gtest.h>

namespace vkt::mrf {
namespace {

TEST(AutoPath, ANearTieOnTheFirstScanStaysOnTheCpuPath) {
  ASSERT_GT(kVulkanMargin, 0.0);
  ASSERT_LT(kVulkanMargin, 0.5);
  for (double cpu_ms : {3.0, 180.0, 1241.8}) {
    // Vulkan slower, equal, and faster by less than the margin: the CPU path.
    for (double vulkan_ms :
         {2 * cpu_ms, cpu_ms, 0.99 * cpu_ms, (1.0 - 0.5 * kVulkanMargin) * cpu_ms,
          (1.0 - kVulkanMargin) * cpu_ms * 1.001})
      EXPECT_FALSE(vulkan_chosen(cpu_ms, vulkan_ms)) << cpu_ms << " against " << vulkan_ms;
    // Faster by the margin or more: Vulkan.
    for (double vulkan_ms : {(1.0 - kVulkanMargin) * cpu_ms * 0.999, 0.5 * cpu_ms, 0.1 * cpu_ms})
      EXPECT_TRUE(vulkan_chosen(cpu_ms, vulkan_ms)) << cpu_ms << " against " << vulkan_ms;
  }
}

}  // namespace
}  // namespace vkt::mrf
