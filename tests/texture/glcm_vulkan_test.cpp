// SPDX-License-Identifier: Apache-2.0
// The Vulkan GLCM pipeline against the CPU reference on fresh random images: matrices and
// every feature within 1e-5 (normwise relative, per feature over all matrices), outputs
// poisoned before the run; plus the closed forms on the GPU and chunked batches.
// Shaders exercised against their CPU reference here: glcm_count, glcm_count_private,
// glcm_count_rows, glcm_reduce_bands, glcm_normalize, glcm_features.
#include <cmath>
#include <random>

#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"
#include "tests/support/vk_test.h"

namespace vkt::texture {
namespace {

// Random textures with structure: a random walk along rows mixed with noise, bent by a square
// so the level distribution is skewed (cluster shade far from 0, correlations not 0).
LevelBatch random_texture(size_t count, int h, int w, int levels, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  LevelBatch b{count, h, w, levels, std::vector<uint8_t>(count * size_t(h) * w)};
  for (size_t n = 0; n < count; ++n) {
    double mix = u(rng);
    for (int y = 0; y < h; ++y) {
      double walk = u(rng);
      for (int x = 0; x < w; ++x) {
        walk = std::clamp(walk + 0.2 * (u(rng) - 0.5), 0.0, 1.0);
        double v = mix * walk + (1 - mix) * u(rng);
        b.pixels[(n * h + y) * size_t(w) + x] =
            uint8_t(std::min(levels - 1.0, std::floor(v * v * levels)));
      }
    }
  }
  return b;
}

struct Case {
  const char* name;
  size_t count;
  int h, w, levels;
  std::vector<Offset> offsets;
  bool symmetric, average;
  const char* convention;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class GlcmVulkanTest : public test::VulkanTest, public ::testing::WithParamInterface<Case> {};

void expect_equivalent(Context& ctx, const LevelBatch& b, const GlcmOptions& o,
                       const Conventions& c, size_t chunk_bytes = GlcmVulkan::kChunkBytes) {
  auto ref_p = glcm_cpu(b, o);
  auto ref_f = features_cpu(ref_p, b.levels, c);
  for (CountMethod method : {CountMethod::Atomic, CountMethod::Private, CountMethod::Rows}) {
    SCOPED_TRACE(method == CountMethod::Atomic    ? "atomic counts"
                 : method == CountMethod::Private ? "private counts"
                                                  : "row counts");
    GlcmVulkan gpu(ctx, b.count, b.height, b.width, b.levels, o, c, chunk_bytes, method);
    EXPECT_EQ(gpu.private_counts(), method == CountMethod::Private);
    gpu.poison_outputs();
    std::vector<float> got_p;
    auto got_f = gpu.run(b, nullptr, &got_p);
    EXPECT_LT(test::normwise_relative_error(got_p, ref_p), 1e-6) << "matrices";
    size_t rows = ref_f.size() / kFeatureCount;
    ASSERT_EQ(got_f.size(), ref_f.size());
    for (int f = 0; f < kFeatureCount; ++f) {
      std::vector<float> g(rows);
      std::vector<double> r(rows);
      for (size_t k = 0; k < rows; ++k) {
        g[k] = got_f[k * kFeatureCount + f];
        r[k] = ref_f[k * kFeatureCount + f];
      }
      EXPECT_LT(test::normwise_relative_error(g, r), 1e-5)
          << feature_names()[f] << " cpu " << r[0] << " gpu " << g[0];
    }
    // Without the matrices the whole batch is one submission: same features.
    gpu.poison_outputs();
    auto again = gpu.run(b);
    EXPECT_EQ(again, got_f);
  }
}

TEST_P(GlcmVulkanTest, MatchesCpuReference) {
  const Case& k = GetParam();
  auto b = random_texture(k.count, k.h, k.w, k.levels,
                          1234 + uint32_t(k.levels) * 7 + uint32_t(k.count));
  expect_equivalent(ctx(), b, GlcmOptions{k.offsets, k.symmetric, k.average},
                    conventions_named(k.convention));
}

const std::vector<Offset> kFour = {{1, 0}, {1, 1}, {0, 1}, {-1, 1}};

INSTANTIATE_TEST_SUITE_P(
    RandomImages, GlcmVulkanTest,
    ::testing::Values(
        Case{"L2_one_offset", 3, 17, 23, 2, {{1, 0}}, false, false, "paper"},
        Case{"L8_four_symmetric", 4, 31, 29, 8, kFour, true, false, "paper"},
        Case{"L32_average_skimage", 5, 40, 33, 32, kFour, true, true, "skimage"},
        Case{"L256_four", 2, 64, 48, 256, kFour, false, false, "paper"},
        Case{"L256_symmetric_skimage", 1, 80, 70, 256, kFour, true, false, "skimage"},
        Case{"L64_odd_offsets", 3, 21, 37, 64, {{2, -1}, {-3, 0}, {0, -2}}, false, true, "paper"}),
    [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

// A camera-sized smooth texture (the benchmark's): near-symmetric level distributions make
// cluster shade a small difference of large terms, the hardest case for float accuracy.
// Auto counts with one atomic per pair on GPUs and without atomics (Private, or Rows for big
// images at many levels) on CPU devices (DeviceInfo::paths; ctest runs both on lavapipe).
TEST_F(GlcmVulkanTest, AutoCountMethodFollowsTheDevicePaths) {
  GlcmOptions o;
  Conventions c;
  GlcmVulkan small(ctx(), 4, 32, 32, 16, o, c);
  GlcmVulkan big(ctx(), 1, 480, 640, 256, o, c);
  if (ctx().info().cpu_paths()) {
    EXPECT_EQ(small.method(), CountMethod::Private);
    EXPECT_EQ(big.method(), CountMethod::Rows);
  } else {
    EXPECT_EQ(small.method(), CountMethod::Atomic);
    EXPECT_EQ(big.method(), CountMethod::Atomic);
  }
}

TEST_F(GlcmVulkanTest, CameraSizedSmoothTextureMatches) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<uint8_t> raw(480 * 640);
  for (int y = 0; y < 480; ++y) {
    double walk = u(rng);
    for (int x = 0; x < 640; ++x) {
      walk = std::clamp(walk + 0.1 * (u(rng) - 0.5), 0.0, 1.0);
      raw[y * 640 + x] = uint8_t(std::min(255.0, 255.0 * (0.7 * walk + 0.3 * u(rng))));
    }
  }
  for (int L : {32, 256}) {
    SCOPED_TRACE(L);
    expect_equivalent(ctx(), quantize_u8(raw, 1, 480, 640, L), GlcmOptions{kFour, true, false},
                      paper_conventions());
  }
}

TEST_F(GlcmVulkanTest, AlternativeConventionsMatch) {
  auto b = random_texture(3, 24, 24, 16, 99);
  Conventions c = paper_conventions();
  c.log_base = 2;
  c.correlation = Conventions::Correlation::Variance;
  c.sum_variance = Conventions::SumVariance::AboutSumEntropy;
  c.homogeneity = Conventions::Homogeneity::Squared;
  c.energy = Conventions::Energy::Root;
  expect_equivalent(ctx(), b, GlcmOptions{kFour, true, false}, c);
}

TEST_F(GlcmVulkanTest, ChunkedBatchMatches) {
  auto b = random_texture(7, 12, 10, 32, 5);
  GlcmOptions o{kFour, false, false};
  // Room for the counts of two images per chunk: four chunks, the last one partial.
  size_t two_images = 2 * kFour.size() * 32 * 32 * sizeof(uint32_t);
  GlcmVulkan probe(ctx(), b.count, b.height, b.width, b.levels, o, paper_conventions(), two_images);
  EXPECT_EQ(probe.chunk_images(), 2u);
  expect_equivalent(ctx(), b, o, paper_conventions(), two_images);
}

TEST_F(GlcmVulkanTest, ClosedFormsOnGpu) {
  const int L = 256;
  LevelBatch b{2, 8, 8, L, std::vector<uint8_t>(128)};
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      b.pixels[y * 8 + x] = 77;                                     // constant
      b.pixels[64 + y * 8 + x] = (x + y) % 2 ? uint8_t(L - 1) : 0;  // checkerboard
    }
  GlcmOptions o{{{1, 0}}, true, false};
  auto f = glcm_features_vulkan(ctx(), b, o, paper_conventions());
  EXPECT_FLOAT_EQ(f[kCorrelation], 1.0f);
  EXPECT_NEAR(f[kContrast], 0.0f, 1e-6);
  EXPECT_NEAR(f[kEnergy], 1.0f, 1e-6);
  EXPECT_NEAR(f[kEntropy], 0.0f, 1e-6);
  EXPECT_NEAR(f[kImc1], 0.0f, 1e-6);
  EXPECT_NEAR(f[kAutocorrelation], 78.0f * 78.0f, 1e-2);
  const float* c = f.data() + kFeatureCount;
  EXPECT_NEAR(c[kCorrelation], -1.0f, 1e-5);
  EXPECT_NEAR(c[kContrast], 255.0f * 255.0f, 1e-1);
  EXPECT_NEAR(c[kHomogeneity], 1.0f / 256.0f, 1e-7);
  EXPECT_NEAR(c[kEntropy], std::log(2.0f), 1e-6);
  EXPECT_NEAR(c[kImc1], -1.0f, 1e-5);
  EXPECT_NEAR(c[kImc2], std::sqrt(0.75f), 1e-5);
  EXPECT_NEAR(c[kSumEntropy], 0.0f, 1e-6);
  EXPECT_NEAR(c[kAutocorrelation], 256.0f, 1e-3);  // levels 1 and 256
}

// lavapipe stops a shader after 65,535 loop iterations: 24,000 rows x (1 + 8 / 4) would be
// 72,000 for one invocation, so every counting method must split the rows into bands.
TEST_F(GlcmVulkanTest, TallImageIsSplitIntoBands) {
  auto b = random_texture(1, 24000, 8, 8, 31);
  GlcmOptions o{kFour, true, false};
  GlcmVulkan probe(ctx(), 1, 24000, 8, 8, o, paper_conventions(), GlcmVulkan::kChunkBytes,
                   CountMethod::Private);
  EXPECT_GE(probe.bands(), 2u);
  expect_equivalent(ctx(), b, o, paper_conventions());
}

// The feature pass runs ~3 L loop iterations per averaged offset: 80 offsets at 256 levels
// exceed lavapipe's budget and are refused with a message, never silently truncated.
TEST_F(GlcmVulkanTest, RejectsTooManyAveragedOffsets) {
  GlcmOptions o{std::vector<Offset>(80, Offset{1, 0}), true, true};
  try {
    GlcmVulkan gpu(ctx(), 1, 16, 16, 256, o, paper_conventions());
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("loop budget"), std::string::npos) << e.what();
  }
  o.offsets.resize(70);  // 3 x 256 x 70 = 53,760: accepted, and right
  auto b = random_texture(1, 16, 16, 256, 3);
  expect_equivalent(ctx(), b, o, paper_conventions());
}

TEST_F(GlcmVulkanTest, RejectsBadBatches) {
  LevelBatch b{1, 2, 2, 4, {0, 1, 2, 9}};
  EXPECT_THROW(glcm_features_vulkan(ctx(), b, GlcmOptions{}, paper_conventions()),
               std::invalid_argument);
  b.pixels[3] = 3;
  EXPECT_THROW(
      glcm_features_vulkan(ctx(), b, GlcmOptions{{{0, 5}}, false, false}, paper_conventions()),
      std::invalid_argument);
  GlcmVulkan gpu(ctx(), 1, 2, 2, 4, GlcmOptions{}, paper_conventions());
  LevelBatch other{2, 2, 2, 4, std::vector<uint8_t>(8, 1)};
  EXPECT_THROW(gpu.run(other), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::texture
