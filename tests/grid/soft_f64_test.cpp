// SPDX-License-Identifier: Apache-2.0
// shaders/soft_f64.glsl compiled as C++ (with glm's uvec2) against the host's double: every
// operation the grid's no-int64 shaders use, on random operands of every magnitude and on
// the special cases, must give the same bits.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include <glm/glm.hpp>

namespace soft {
using uint = uint32_t;
using glm::uvec2;
inline int sf_clz32(uint x) { return __builtin_clz(x); }
inline uvec2 sf_mul32(uint a, uint b) {
  uint64_t p = uint64_t(a) * b;
  return uvec2(uint(p), uint(p >> 32));
}
inline uint sf_f32_bits(float f) { return std::bit_cast<uint>(f); }
inline float sf_f32_from_bits(uint b) { return std::bit_cast<float>(b); }
#include "shaders/soft_f64.glsl"
}  // namespace soft

namespace {

glm::uvec2 bits(double d) {
  uint64_t b = std::bit_cast<uint64_t>(d);
  return {uint32_t(b), uint32_t(b >> 32)};
}
double value(glm::uvec2 v) { return std::bit_cast<double>(uint64_t(v.y) << 32 | v.x); }

// Same bits, or both NaN.
::testing::AssertionResult same(double want, glm::uvec2 got, const char* what, double a,
                                double b = 0) {
  double g = value(got);
  if ((std::isnan(want) && std::isnan(g)) ||
      std::bit_cast<uint64_t>(want) == std::bit_cast<uint64_t>(g))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << what << "(" << std::hexfloat << a << ", " << b << ") = " << want << ", soft " << g;
}

// Random doubles: random sign, exponent over the whole range or near 0, random fraction;
// some share the other operand's exponent (cancellation), some are subnormal or special.
struct Operands {
  std::mt19937_64 rng{20260};
  double any() {
    uint64_t r = rng();
    switch (r % 16) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return std::numeric_limits<double>::infinity();
      case 3: return std::bit_cast<double>(rng() & 0x800fffffffffffffull);  // subnormal
      case 4: return std::numeric_limits<double>::quiet_NaN();
      case 5: return double(int64_t(rng()) >> (rng() % 64));  // integers
      default: break;
    }
    uint64_t e = (r % 3 == 0) ? rng() % 2047 : 1023 - 60 + rng() % 120;
    return std::bit_cast<double>((rng() & 0x800fffffffffffffull) | e << 52);
  }
  // b near a: same exponent, or a's neighbours
  double near(double a) {
    uint64_t b = std::bit_cast<uint64_t>(a);
    switch (rng() % 3) {
      case 0: return std::bit_cast<double>(b ^ (rng() & 0x000fffffffffffffull));
      case 1: return std::bit_cast<double>(b + rng() % 5 - 2);
      default: return -std::bit_cast<double>(b ^ (rng() & 0xffull));
    }
  }
};

constexpr int kOperations = 300000;

TEST(SoftF64, AddSubMulDivAsTheHost) {
  Operands o;
  for (int i = 0; i < kOperations; ++i) {
    double a = o.any(), b = (i % 4 == 0) ? o.near(a) : o.any();
    ASSERT_TRUE(same(a + b, soft::sf_add(bits(a), bits(b)), "add", a, b));
    ASSERT_TRUE(same(a - b, soft::sf_sub(bits(a), bits(b)), "sub", a, b));
    ASSERT_TRUE(same(a * b, soft::sf_mul(bits(a), bits(b)), "mul", a, b));
    ASSERT_TRUE(same(a / b, soft::sf_div(bits(a), bits(b)), "div", a, b));
    ASSERT_EQ(a < b, soft::sf_lt(bits(a), bits(b))) << std::hexfloat << a << " < " << b;
  }
}

// The lean sf_mul_n, sf_add_n, sf_sub_n on their domain (operands zero or normal, results zero
// or normal: exponents within +-300 here): random magnitudes, signed zeros, cancellation (the
// same exponent, neighbours, x and -x), operands far apart (the sticky bit), ties.
TEST(SoftF64, LeanOperationsAsTheHostOnTheirDomain) {
  std::mt19937_64 rng(20261);
  auto normal = [&] {
    uint64_t e = 1023 - 300 + rng() % 601;
    return std::bit_cast<double>((rng() & 0x800fffffffffffffull) | e << 52);
  };
  auto operand = [&]() -> double {
    switch (rng() % 16) {
      case 0: return 0.0;
      case 1: return -0.0;
      case 2: return double(int64_t(rng()) >> (rng() % 64));  // integers
      default: return normal();
    }
  };
  auto other = [&](double a) -> double {
    uint64_t b = std::bit_cast<uint64_t>(a);
    switch (rng() % 8) {
      case 0: return a;
      case 1: return -a;
      case 2: return std::bit_cast<double>(b ^ (rng() & 0x000fffffffffffffull));  // same exponent
      case 3: return std::bit_cast<double>(b + rng() % 5 - 2);                    // neighbours
      case 4: return -std::bit_cast<double>(b ^ (rng() & 0xffull));
      case 5: return std::ldexp(a, -int(rng() % 70)) * (rng() % 2 ? 1.0 : -1.0);  // far apart
      case 6: return std::ldexp(1.0, int(rng() % 120) - 60) * (rng() % 2 ? 1.0 : -1.0);  // ties
      default: return operand();
    }
  };
  auto in_domain = [](double x) { return x == 0.0 || std::isnormal(x); };
  int checked = 0;
  for (int i = 0; i < kOperations; ++i) {
    double a = operand(), b = (i % 2) ? other(a) : operand();
    if (!in_domain(a) || !in_domain(b)) continue;  // neighbours of 0 are subnormal
    ASSERT_TRUE(same(a + b, soft::sf_add_n(bits(a), bits(b)), "add_n", a, b));
    ASSERT_TRUE(same(b + a, soft::sf_add_n(bits(b), bits(a)), "add_n", b, a));
    ASSERT_TRUE(same(a - b, soft::sf_sub_n(bits(a), bits(b)), "sub_n", a, b));
    ASSERT_TRUE(same(a * b, soft::sf_mul_n(bits(a), bits(b)), "mul_n", a, b));
    double c = (i % 3) ? other(a) : std::ldexp(1.0, int(rng() % 80) - 40);
    if (!in_domain(c)) continue;
    ASSERT_TRUE(same(a * c, soft::sf_mul_n(bits(a), bits(c)), "mul_n", a, c));
    ++checked;
  }
  EXPECT_GT(checked, kOperations / 2);
}

TEST(SoftF64, SqrtAsTheHost) {
  Operands o;
  for (int i = 0; i < kOperations; ++i) {
    double a = o.any();
    if (i % 2) a = std::abs(a);
    ASSERT_TRUE(same(std::sqrt(a), soft::sf_sqrt(bits(a)), "sqrt", a));
    double s = std::sqrt(std::abs(a));  // squares of doubles: exact roots and their neighbours
    double sq = s * s;
    ASSERT_TRUE(same(std::sqrt(sq), soft::sf_sqrt(bits(sq)), "sqrt", sq));
  }
}

// sf_sqrt_to_f32 = float(sqrt(x)) for x >= 0: every magnitude (float results subnormal, zero
// and infinite included: the fallback), exact squares, and the double-rounding cases: sqrt(N)
// next to a float midpoint m = 8 q + 4 (N = m^2 - 2 .. m^2 + 2, times even powers of two).
TEST(SoftF64, SqrtToFloatAsTheHost) {
  Operands o;
  std::mt19937_64 rng(20262);
  auto check = [](double a) {
    float want = float(std::sqrt(a)), got = soft::sf_sqrt_to_f32(bits(a));
    return (std::isnan(want) && std::isnan(got)) ||
           std::bit_cast<uint32_t>(want) == std::bit_cast<uint32_t>(got);
  };
  for (int i = 0; i < kOperations; ++i) {
    double a = std::abs(o.any());
    ASSERT_TRUE(check(a)) << std::hexfloat << a;
    double s = double(float(std::sqrt(a)));  // squares of floats and their neighbours
    double sq = std::nextafter(s * s, (i % 3 == 0) ? 0.0 : (i % 3 == 1) ? INFINITY : s * s);
    ASSERT_TRUE(check(sq)) << std::hexfloat << sq;
    const uint64_t m = 8 * ((uint64_t(1) << 23) + rng() % ((uint64_t(1) << 23) / 3)) + 4;
    const int k = int(rng() % 5) - 2;  // N = m^2 + k in [2^52, 2^53), or 2M in [2^53, 2^54)
    const double scale = std::ldexp(1.0, 2 * (int(rng() % 200) - 100));
    ASSERT_TRUE(check(double(m * m + uint64_t(int64_t(k))) * scale)) << m << " " << k;
    const uint64_t m2 = 8 * ((uint64_t(1) << 23) * 3 / 2 + rng() % ((uint64_t(1) << 22))) + 4;
    if (k % 2 == 0) {
      ASSERT_TRUE(check(double(m2 * m2 + uint64_t(int64_t(k))) * scale)) << m2;
    }
  }
  EXPECT_TRUE(check(0.0));
  EXPECT_TRUE(check(-0.0));
  EXPECT_TRUE(check(-1.0));
}

TEST(SoftF64, ConversionsAsTheHost) {
  Operands o;
  std::mt19937_64 rng(7);
  for (int i = 0; i < kOperations; ++i) {
    uint64_t u = rng() >> (rng() % 64);
    int64_t s = int64_t(rng()) >> (rng() % 64);
    glm::uvec2 ub(uint32_t(u), uint32_t(u >> 32)), sb(uint32_t(s), uint32_t(uint64_t(s) >> 32));
    ASSERT_TRUE(same(double(u), soft::sf_from_u64(ub), "from_u64", double(u)));
    ASSERT_TRUE(same(double(s), soft::sf_from_i64(sb), "from_i64", double(s)));
    ASSERT_TRUE(same(double(int32_t(s)), soft::sf_from_i32(int32_t(s)), "from_i32", double(s)));
    ASSERT_TRUE(same(double(uint32_t(u)), soft::sf_from_u32(uint32_t(u)), "from_u32", double(u)));
    if (u >> 63 == 0) {
      ASSERT_TRUE(same(double(u), soft::sf_from_u64_n(ub), "from_u64_n", double(u)));
    }
    ASSERT_TRUE(same(double(int32_t(s)), soft::sf_from_i32_n(int32_t(s)), "from_i32_n", double(s)));
    if (s != std::numeric_limits<int64_t>::min()) {
      ASSERT_TRUE(same(double(s), soft::sf_from_i64_n(sb), "from_i64_n", double(s)));
    }
    double d = o.any();
    float f = float(d), g = soft::sf_to_f32(bits(d));
    ASSERT_TRUE((std::isnan(f) && std::isnan(g)) ||
                std::bit_cast<uint32_t>(f) == std::bit_cast<uint32_t>(g))
        << std::hexfloat << d << " -> " << f << ", soft " << g;
    if (d == 0.0 ||
        (std::abs(d) >= double(std::numeric_limits<float>::min()) && std::isfinite(f))) {
      float g2 = soft::sf_to_f32_n(bits(d));
      ASSERT_EQ(std::bit_cast<uint32_t>(f), std::bit_cast<uint32_t>(g2))
          << std::hexfloat << d << " -> " << f << ", soft (lean) " << g2;
    }
    double dn =
        std::ldexp(double(int64_t(rng() | (uint64_t(1) << 62))), -int(rng() % 150));  // >= 2^-88
    float fn = float(dn), gn = soft::sf_to_f32_n(bits(dn));
    ASSERT_EQ(std::bit_cast<uint32_t>(fn), std::bit_cast<uint32_t>(gn)) << std::hexfloat << dn;
    float h = std::bit_cast<float>(uint32_t(rng()));
    ASSERT_TRUE(same(double(h), soft::sf_from_f32(h), "from_f32", double(h)));
  }
  int64_t edge[] = {0,
                    1,
                    -1,
                    std::numeric_limits<int64_t>::min(),
                    std::numeric_limits<int64_t>::max(),
                    (int64_t(1) << 53) + 1};
  for (int64_t s : edge) {
    glm::uvec2 sb(uint32_t(s), uint32_t(uint64_t(s) >> 32));
    EXPECT_TRUE(same(double(s), soft::sf_from_i64(sb), "from_i64", double(s)));
  }
}

}  // namespace
