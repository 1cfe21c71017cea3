// SPDX-License-Identifier: Apache-2.0
// The staging buffer belongs to its Context: two staged contexts used in turn keep their own,
// and each round-trips data exactly.
#include "runtime/staging_buffer.h"

#include <thread>

#include "runtime/buffer.h"
#include "runtime/context.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

class StagingBufferTest : public test::VulkanTest {};

std::unique_ptr<Context> make_staged() {
  ContextOptions o;
  o.force_staging = true;
  o.pipeline_cache = false;
  return std::make_unique<Context>(o);
}

TEST_F(StagingBufferTest, EachContextKeepsItsOwn) {
  auto a = make_staged(), b = make_staged();
  ASSERT_TRUE(a->use_staging() && b->use_staging());
  auto big = test::random_floats(1 << 18, 5), small = test::random_floats(100, 6);  // 1 MiB
  Buffer<float> in_a(*a, std::span<const float>(big));
  Buffer<float> in_b(*b, std::span<const float>(small));
  EXPECT_EQ(a->staging().bytes(), size_t(1) << 20);
  EXPECT_EQ(b->staging().bytes(), size_t(1) << 16);
  EXPECT_EQ(in_b.download(), small);
  EXPECT_EQ(in_a.download(), big);  // b's use in between did not touch a's
  EXPECT_EQ(a->staging().bytes(), size_t(1) << 20);
}

TEST_F(StagingBufferTest, AContextMayMoveToAnotherThread) {
  auto a = make_staged();
  auto v = test::random_floats(5000, 7);
  Buffer<float> buf(*a, std::span<const float>(v));
  std::vector<float> got;
  std::thread([&] { got = buf.download(); }).join();  // one thread at a time, as documented
  EXPECT_EQ(got, v);
  EXPECT_EQ(buf.download(), v);
}

}  // namespace
}  // namespace vkt
