// SPDX-License-Identifier: Apache-2.0
// The validation layer is really on in the tests, and it catches a missing barrier.
#include "runtime/command_list.h"

#include <cstdlib>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

struct NPush {
  uint32_t n;
};

class ValidationTest : public test::VulkanTest {};

TEST_F(ValidationTest, LayerIsOnUnderCtest) {
  const char* v = std::getenv("VKTERRAIN_VALIDATION");
  if (!v || *v != '1') GTEST_SKIP() << "run through ctest (VKTERRAIN_VALIDATION=1)";
  EXPECT_TRUE(ctx().validation_enabled());
}

TEST_F(ValidationTest, MissingBarrierIsReportedBySynchronizationValidation) {
  if (!ctx().validation_enabled()) GTEST_SKIP() << "validation off";
  const uint32_t n = 64;
  Buffer<uint32_t> a(ctx(), n), b(ctx(), n);
  a.fill_bytes(0);
  Kernel k(ctx(), "shift_increment");
  CommandList list(ctx());
  uint64_t before = Context::validation_message_count();  // reported while recording
  list.begin();
  list.dispatch(k, {&a, &b}, NPush{n}, {n});
  list.concurrent();  // wrong on purpose: the next dispatch reads what this one wrote
  list.dispatch(k, {&b, &a}, NPush{n}, {n});
  list.end();
  list.run();
  uint64_t reported = Context::validation_message_count() - before;
  Context::forget_validation_messages(reported);
  EXPECT_GE(reported, 1u) << "a read-after-write hazard must be reported";
}

}  // namespace
}  // namespace vkt
