// SPDX-License-Identifier: Apache-2.0
// The Vulkan GLCM pipeline: a counting pass (shaders/glcm_count.comp with atomics on GPUs;
// glcm_count_private.comp + glcm_reduce_bands.comp or glcm_count_rows.comp on CPU devices, see
// CountMethod) and glcm_features.comp (one workgroup per matrix, reading the integer counts:
// symmetrisation, normalisation and averaging happen there), all in one command list;
// glcm_normalize.comp writes the normalised float matrices only when the caller asks for them.
// Same results as glcm_cpu + features_cpu (host/texture/glcm.h, features.h) in float: within
// 1e-5 relative per feature (tests/texture; ~1e-7 measured, float-float moments).
//
// Memory: the raw counts of a chunk of images take images x offsets x L^2 x 4 bytes; big
// batches at many levels are processed in chunks of at most kChunkBytes (and at most 65535
// matrices, the workgroup-count limit), recorded into the same command list.
#pragma once
#include <memory>
#include <optional>
#include <vector>

#include "host/texture/features.h"
#include "host/texture/glcm.h"

namespace vkt::texture {

struct CountPush {
  uint32_t width, height, images, first_image, levels, offset_count;
};
static_assert(sizeof(CountPush) == 24);

struct CountPrivatePush {
  uint32_t width, height, images, first_image, levels, offset_count, bands;
};
static_assert(sizeof(CountPrivatePush) == 28);

struct ReduceBandsPush {
  uint32_t per_image, bands, images;
};
static_assert(sizeof(ReduceBandsPush) == 12);

struct NormalizePush {
  uint32_t levels, offset_count, matrices_out, symmetric, average;
};
static_assert(sizeof(NormalizePush) == 20);

struct FeaturesPush {
  uint32_t levels, offset_count, symmetric, average, first_matrix;
  float first_level;
  uint32_t homogeneity_squared, energy_root, correlation_variance, sum_variance_entropy;
  float constant_correlation, inv_ln_base;
};
static_assert(sizeof(FeaturesPush) == 48);

// How the counting pass avoids conflicts. Atomic: one invocation per pixel, atomicAdd into the
// matrices (GPUs). Private: invocations (image, row band, offset), eight per workgroup, count
// serially into histograms they own, bands summed afterwards (no atomics: lavapipe's cost ~17
// cycles per lane). Rows: a workgroup's eight invocations are row bands of one matrix and add
// into it atomically (nothing to sum). Auto: Atomic on GPUs; on CPU devices Private when
// L <= 64 or when no bands are needed, else Rows. lavapipe stops a shader's loops after 65535
// iterations in all (gallivm's loop limiter), so the CPU passes split images into row bands
// whose rows + rows x ceil(width / 4) stay under kMaxLoopIterations.
enum class CountMethod { Auto, Atomic, Private, Rows };
constexpr size_t kMaxLoopIterations = 60000;  // below lavapipe's 65,535, with a margin

// Buffers and kernels for one batch shape (count x height x width at `levels`); run() may be
// called again and again with new pixels of that shape without allocating.
class GlcmVulkan {
 public:
  static constexpr size_t kChunkBytes = size_t(64) << 20;

  GlcmVulkan(Context& ctx, size_t count, int height, int width, int levels,
             const GlcmOptions& options, const Conventions& conventions,
             size_t chunk_bytes = kChunkBytes, CountMethod method = CountMethod::Auto);
  ~GlcmVulkan();

  // Fills the (allocated) matrices and features buffers with NaN bytes (tests: an unwritten element
  // fails).
  void poison_outputs();

  // Features [matrix][kFeatureCount]. With `matrices`, also the normalised GLCMs [matrix][L][L]
  // (then each chunk is its own submission).
  std::vector<float> run(const LevelBatch& batch, Profiler* profiler = nullptr,
                         std::vector<float>* matrices = nullptr);

  size_t matrix_count() const { return matrices_; }
  size_t chunk_images() const { return chunk_images_; }
  bool private_counts() const { return private_counts_; }
  CountMethod method() const { return method_; }
  uint32_t bands() const { return bands_; }

 private:
  void ensure_matrices();
  void record_chunk(CommandList& list, size_t first_image, size_t images, bool with_matrices);

  Context& ctx_;
  size_t count_;
  int height_, width_, levels_;
  GlcmOptions options_;
  CountMethod method_;
  uint32_t row_bands_;  // Rows: bands per (image, offset), a multiple of the workgroup size
  FeaturesPush features_push_{};
  size_t matrices_;
  bool private_counts_;
  uint32_t size_bands_;  // private counts: bands that keep each invocation's loop short
  size_t chunk_images_;
  uint32_t bands_;
  Kernel count_kernel_, normalize_kernel_, features_kernel_;
  std::unique_ptr<Kernel> private_kernel_, reduce_kernel_, rows_kernel_;
  std::unique_ptr<Buffer<uint32_t>> bands_buf_;
  Buffer<uint32_t> levels_buf_;
  Buffer<int32_t> offsets_buf_;
  Buffer<float> scale_buf_;
  Buffer<uint32_t> counts_buf_;
  Buffer<float> features_buf_;
  std::unique_ptr<Buffer<float>> matrices_buf_;  // allocated on the first run that wants matrices
  CommandList list_;
};

// One-shot convenience: validate, build the pipeline, run once.
std::vector<float> glcm_features_vulkan(Context& ctx, const LevelBatch& batch,
                                        const GlcmOptions& options, const Conventions& conventions,
                                        Profiler* profiler = nullptr,
                                        std::vector<float>* matrices = nullptr);

}  // namespace vkt::texture
