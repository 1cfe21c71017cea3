// SPDX-License-Identifier: Apache-2.0
#include "host/common/long_run.h"

#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define VKT_OWN_ALLOCATOR 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define VKT_OWN_ALLOCATOR 1
#endif

namespace vkt {

bool tune_heap_for_long_run() {
#if defined(__GLIBC__) && !defined(VKT_OWN_ALLOCATOR)
  if (std::getenv("MALLOC_MMAP_THRESHOLD_")) return false;  // the user's own setting
  return mallopt(M_MMAP_THRESHOLD, int(kLongRunMmapThreshold)) == 1;
#else
  return false;
#endif
}

}  // namespace vkt
