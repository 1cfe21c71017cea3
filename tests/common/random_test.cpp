// SPDX-License-Identifier: Apache-2.0
// The SVM folds' shuffle (host/common/random.h): the order libstdc++'s std::shuffle gives over
// std::mt19937, on both of its paths (two swap positions a draw below n = 65536, one above),
// and a known answer that holds on any standard library.
#include "host/common/random.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <vector>

namespace vkt {
namespace {

std::vector<size_t> iota(size_t n) {
  std::vector<size_t> v(n);
  std::iota(v.begin(), v.end(), size_t(0));
  return v;
}

std::vector<size_t> ours(size_t n, uint32_t seed) {
  std::vector<size_t> v = iota(n);
  Mt19937 g(seed);
  shuffle(std::span<size_t>(v), g);
  return v;
}

TEST(Shuffle, KnownAnswer) {
  EXPECT_EQ(ours(10, 1), (std::vector<size_t>{9, 0, 2, 5, 7, 4, 6, 3, 1, 8}));
}

TEST(Shuffle, IsAPermutation) {
  for (size_t n : {0, 1, 2, 3, 17, 1000}) {
    std::vector<size_t> v = ours(n, 7);
    std::sort(v.begin(), v.end());
    EXPECT_EQ(v, iota(n)) << n;
  }
}

#ifdef __GLIBCXX__
TEST(Shuffle, EqualsLibstdcxxStdShuffle) {
  std::vector<size_t> sizes;
  for (size_t n = 0; n <= 64; ++n) sizes.push_back(n);
  for (size_t n : {255, 256, 1001, 65535, 65536, 100000}) sizes.push_back(n);
  for (uint32_t seed : {1u, 2u, 12345u, 0xffffffffu}) {
    for (size_t n : sizes) {
      std::vector<size_t> expect = iota(n);
      std::mt19937 g(seed);
      std::shuffle(expect.begin(), expect.end(), g);
      ASSERT_EQ(ours(n, seed), expect) << "n " << n << ", seed " << seed;
    }
  }
}
#endif

}  // namespace
}  // namespace vkt
