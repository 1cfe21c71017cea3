// SPDX-License-Identifier: Apache-2.0
// Philox4x32-10: known answers (Random123 kat_vectors), and C++ == GLSL word for word on
// random counters; the explicit exp used by the sweeps, C++ == GLSL and close to std::exp.
#include "host/common/philox.h"

#include <cmath>

#include "host/mrf/gibbs_math.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

TEST(Philox, KnownAnswers) {
  EXPECT_EQ(philox4x32_10({0, 0, 0, 0}, {0, 0}),
            (Philox4x32Counter{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(philox4x32_10({~0u, ~0u, ~0u, ~0u}, {~0u, ~0u}),
            (Philox4x32Counter{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(
      philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, {0xa4093822, 0x299f31d0}),
      (Philox4x32Counter{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(Philox, UniformIsInUnitInterval) {
  EXPECT_EQ(philox_uniform(0), 0.0f);
  EXPECT_LT(philox_uniform(0xffffffffu), 1.0f);
  EXPECT_EQ(philox_uniform(0x80000000u), 0.5f);
}

TEST(ExpNeg, CloseToStdExp) {
  EXPECT_EQ(mrf::exp_neg(0.0f), 1.0f);
  EXPECT_EQ(mrf::exp_neg(-88.0f), 0.0f);
  for (float x = -86.9f; x <= 0.0f; x += 0.0137f) {
    double ref = std::exp(double(x));
    EXPECT_NEAR(mrf::exp_neg(x) / ref, 1.0, 1.1e-5) << x;
  }
}

class PhiloxVulkanTest : public test::VulkanTest {};

TEST_F(PhiloxVulkanTest, GlslMatchesCpp) {
  const uint32_t n = 1003;
  auto words = test::random_uints(4 * n, 77);
  auto args = test::random_floats(n, 78, -90.0f, 0.0f);
  args[0] = 0.0f;
  args[1] = -87.0f;
  Buffer<uint32_t> counters(ctx(), words), out(ctx(), 4 * n);
  Buffer<float> bargs(ctx(), args), exps(ctx(), n);
  out.fill_bytes(0xab);
  exps.fill_bytes(0xff);
  Kernel kernel(ctx(), "philox_check", {64, 1, 1});
  struct Push {
    uint32_t n, key0, key1;
  } push{n, 0xdeadbeef, 12345};
  CommandList list(ctx());
  list.begin();
  list.dispatch(kernel, {&counters, &out, &bargs, &exps}, push, {n});
  list.end();
  list.run();
  auto got = out.download();
  auto got_exp = exps.download();
  for (uint32_t i = 0; i < n; ++i) {
    auto want = philox4x32_10({words[4 * i], words[4 * i + 1], words[4 * i + 2], words[4 * i + 3]},
                              {0xdeadbeef, 12345});
    for (int w = 0; w < 4; ++w)
      ASSERT_EQ(got[4 * i + w], want[w]) << "counter " << i << " word " << w;
    ASSERT_EQ(got_exp[i], mrf::exp_neg(args[i])) << "exp_neg(" << args[i] << ")";
  }
}

}  // namespace
}  // namespace vkt
