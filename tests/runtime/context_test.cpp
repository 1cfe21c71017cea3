// SPDX-License-Identifier: Apache-2.0
// Several Vulkan instances in one process: Context::list_devices() (a throw-away instance) and
// a second Context, with or without the validation layer, while a Context lives. Each context
// keeps working and is destroyed cleanly (the process-wide entry points are never replaced by
// another instance's: the crash in ~Context this guards against was a null
// vkDestroyDebugUtilsMessengerEXT left by list_devices()'s instance).
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

struct NPush {
  uint32_t n;
};

// One shift_increment dispatch on `context`: out[i] = i + 2 for in[i] = i (i + 1 < n).
void expect_dispatch_works(Context& context) {
  const uint32_t n = 64;
  std::vector<uint32_t> in(n);
  for (uint32_t i = 0; i < n; ++i) in[i] = i;
  Buffer<uint32_t> a(context, std::span<const uint32_t>(in)), b(context, n);
  Kernel k(context, "shift_increment");
  CommandList list(context);
  list.begin();
  list.dispatch(k, {&a, &b}, NPush{n}, {n});
  list.end();
  list.run();
  std::vector<uint32_t> out = b.download();
  for (uint32_t i = 0; i + 1 < n; ++i) ASSERT_EQ(out[i], i + 2) << "i = " << i;
  EXPECT_EQ(out[n - 1], 1u);
}

ContextOptions options(bool validation) {
  ContextOptions o;
  o.validation = validation;
  o.pipeline_cache = false;
  return o;
}

class ContextTest : public test::VulkanTest {};

TEST_F(ContextTest, ListDevicesWhileAContextLives) {
  // Validation as the shared context has it (on under ctest): the messenger is what broke.
  auto own = std::make_unique<Context>(options(ctx().validation_enabled()));
  int chosen = -1;
  std::vector<DeviceInfo> devices = Context::list_devices(&chosen);
  ASSERT_FALSE(devices.empty());
  EXPECT_GE(chosen, 0);
  EXPECT_EQ(own->validation_enabled(), ctx().validation_enabled());
  expect_dispatch_works(*own);
  Context::list_devices();
  own.reset();  // crashed here before the fix
  expect_dispatch_works(ctx());
  EXPECT_FALSE(Context::list_devices().empty());
}

// Issue 30 item 5: two contexts of this test's own (three with the shared one), devices listed
// before, between and after they are made, and each destroyed first in turn while the other lives.
TEST_F(ContextTest, TwoContextsWithDevicesListedBetween) {
  for (bool first_goes_first : {true, false}) {
    SCOPED_TRACE(first_goes_first ? "first made, first destroyed" : "last made, first destroyed");
    const ContextOptions o = options(ctx().validation_enabled());
    const size_t listed = Context::list_devices().size();
    auto first = std::make_unique<Context>(o);
    EXPECT_EQ(Context::list_devices().size(), listed);
    auto second = std::make_unique<Context>(o);
    EXPECT_EQ(Context::list_devices().size(), listed);
    expect_dispatch_works(*first);
    expect_dispatch_works(*second);
    std::unique_ptr<Context>& gone = first_goes_first ? first : second;
    std::unique_ptr<Context>& kept = first_goes_first ? second : first;
    gone.reset();
    EXPECT_EQ(Context::list_devices().size(), listed);
    expect_dispatch_works(*kept);
    kept.reset();
    EXPECT_EQ(Context::list_devices().size(), listed);
  }
  expect_dispatch_works(ctx());
}

TEST_F(ContextTest, ContextsWithAndWithoutValidationOutliveEachOther) {
  if (!ctx().validation_enabled()) GTEST_SKIP() << "validation off (run through ctest)";
  // VKTERRAIN_VALIDATION=1 switches every context's layer on; a context without it is made
  // with the variable unset for its construction only.
  auto with_layer = std::make_unique<Context>(options(true));
  std::unique_ptr<Context> without_layer;
  {
    const char* old = std::getenv("VKTERRAIN_VALIDATION");
    std::string saved = old ? old : "";
    unsetenv("VKTERRAIN_VALIDATION");
    without_layer = std::make_unique<Context>(options(false));
    if (old) setenv("VKTERRAIN_VALIDATION", saved.c_str(), 1);
  }
  ASSERT_TRUE(with_layer->validation_enabled());
  ASSERT_FALSE(without_layer->validation_enabled());
  expect_dispatch_works(*with_layer);
  expect_dispatch_works(*without_layer);
  with_layer.reset();  // the layered instance goes first while the other lives
  expect_dispatch_works(*without_layer);
  without_layer.reset();
  auto again = std::make_unique<Context>(options(true));
  expect_dispatch_works(*again);
  again.reset();
  expect_dispatch_works(ctx());
}

}  // namespace
}  // namespace vkt
