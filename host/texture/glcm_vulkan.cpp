// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   glcm_count          counting with atomics (GPUs)
//   glcm_count_private  counting without atomics, per band (CPU devices), then
//   glcm_reduce_bands   the bands' histograms summed
//   glcm_count_rows     counting per band of rows (CPU devices)
//   glcm_normalize      counts -> p(i, j)
//   glcm_features       the Haralick features
#include "host/texture/glcm_vulkan.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace vkt::texture {
namespace {

// Feature workgroup: a power of two (the shader's tree reduction needs it) near L, since most
// loops run over L or 2L - 1 entries and every reduction step is a barrier.
uint32_t feature_group(int levels) { return levels <= 32 ? 32u : levels <= 64 ? 64u : 256u; }

size_t chunk_for(const Context& ctx, size_t count, size_t offsets, int levels, bool average,
                 size_t chunk_bytes, uint32_t bands) {
  size_t matrix_bytes = bands * offsets * size_t(levels) * size_t(levels) * sizeof(uint32_t);
  size_t budget = std::min<size_t>(chunk_bytes, ctx.limits().maxStorageBufferRange);
  size_t by_memory = std::max<size_t>(1, budget / matrix_bytes);
  size_t by_groups = 65535 / (average ? 1 : offsets);
  return std::max<size_t>(1, std::min({count, by_memory, by_groups, size_t(65535)}));
}

// Row bands per image for the private pass: an invocation's loop iterations (rows + rows x
// ceil(run / 4)) stay under kMaxLoopIterations.
uint32_t serial_bands(int height, int width) {
  size_t per_row = 1 + (size_t(width) + 3) / 4;
  size_t rows_per_band = std::max<size_t>(1, kMaxLoopIterations / per_row);
  return uint32_t(std::max<size_t>(1, (size_t(height) + rows_per_band - 1) / rows_per_band));
}

// Rows counting: bands per (image, offset) such that an invocation's loop iterations (rows +
// rows x ceil(run / 4)) stay under kMaxLoopIterations; at least the workgroup's 8 lanes.
constexpr uint32_t kRowsGroup = 8;
uint32_t rows_bands(int height, int width) {
  size_t per_row = 1 + (size_t(width) + 3) / 4;
  size_t rows_per_band = std::max<size_t>(1, kMaxLoopIterations / per_row);
  size_t bands = (size_t(height) + rows_per_band - 1) / rows_per_band;
  return uint32_t((std::max<size_t>(bands, 1) + kRowsGroup - 1) / kRowsGroup * kRowsGroup);
}

// CPU devices: the atomic-free private pass where its per-band histograms are small or not
// needed (one band: a batch of small images), the row pass (atomics, no band histograms to clear
// and sum) for big images at many levels; other devices: one atomic per pixel and offset.
// (Measured on lavapipe, perf/results/bench_texture.md and its history in git: at 32 levels
// private needs half the CPU time of rows; at 256 levels on 640 x 480, where private clears and
// sums 4 MiB of band histograms, rows wins.)
CountMethod resolve(CountMethod m, const Context& ctx, size_t count, size_t offsets, int height,
                    int width, int levels) {
  if (m != CountMethod::Auto) return m;
  if (!ctx.info().cpu_paths()) return CountMethod::Atomic;
  bool one_band = serial_bands(height, width) == 1 && count * offsets >= 16;
  return levels <= 64 || one_band ? CountMethod::Private : CountMethod::Rows;
}

FeaturesPush features_push(int levels, const Conventions& c) {
  FeaturesPush p{};
  p.levels = uint32_t(levels);
  p.first_level = float(c.first_level);
  p.homogeneity_squared = c.homogeneity == Conventions::Homogeneity::Squared;
  p.energy_root = c.energy == Conventions::Energy::Root;
  p.correlation_variance = c.correlation == Conventions::Correlation::Variance;
  p.sum_variance_entropy = c.sum_variance == Conventions::SumVariance::AboutSumEntropy;
  p.constant_correlation = float(c.constant_correlation);
  p.inv_ln_base = float(1.0 / std::log(c.log_base));
  return p;
}

std::vector<int32_t> flat_offsets(const std::vector<Offset>& offsets) {
  std::vector<int32_t> v;
  for (Offset o : offsets) v.insert(v.end(), {o.dx, o.dy});
  return v;
}

std::vector<float> offset_scales(const GlcmOptions& o, int height, int width) {
  std::vector<float> s;
  for (Offset off : o.offsets) {
    double total = double(pair_count(off, height, width)) * (o.symmetric ? 2.0 : 1.0);
    double scale = 1.0 / (total * (o.average ? double(o.offsets.size()) : 1.0));
    float hi = float(scale);
    s.push_back(hi);  // float-float: the features pass needs the means to ~1e-10
    s.push_back(float(scale - double(hi)));
  }
  return s;
}

}  // namespace

GlcmVulkan::GlcmVulkan(Context& ctx, size_t count, int height, int width, int levels,
                       const GlcmOptions& options, const Conventions& conventions,
                       size_t chunk_bytes, CountMethod method)
    : ctx_(ctx),
      count_(count),
      height_(height),
      width_(width),
      levels_(levels),
      options_(options),
      method_(resolve(method, ctx, count, options.offsets.size(), height, width, levels)),
      row_bands_(rows_bands(height, width)),
      features_push_(features_push(levels, conventions)),
      matrices_(count * (options.average ? 1 : options.offsets.size())),
      private_counts_(method_ == CountMethod::Private),
      size_bands_(private_counts_ ? serial_bands(height, width) : 1u),
      chunk_images_(chunk_for(ctx, count, options.offsets.size(), levels, options.average,
                              chunk_bytes, size_bands_)),
      // Also enough (offset, band, image) invocations for two workgroups of 8 (two CPU threads).
      bands_(private_counts_ ? std::max(size_bands_,
                                        uint32_t((16 + chunk_images_ * options.offsets.size() - 1) /
                                                 (chunk_images_ * options.offsets.size())))
                             : size_bands_),
      count_kernel_(ctx, "glcm_count", {16, 16, 1}),
      normalize_kernel_(ctx, "glcm_normalize", {256, 1, 1}),
      features_kernel_(ctx, "glcm_features", {feature_group(levels), 1, 1}),
      levels_buf_(ctx, (count * size_t(height) * size_t(width) + 3) / 4 +
                           2),  // glcm_count_rows reads a word ahead
      offsets_buf_(ctx, std::span<const int32_t>(flat_offsets(options.offsets))),
      scale_buf_(ctx, std::span<const float>(offset_scales(options, height, width))),
      counts_buf_(ctx, chunk_images_ * options.offsets.size() * size_t(levels) * size_t(levels)),
      features_buf_(ctx, matrices_ * kFeatureCount),
      list_(ctx) {
  if (!(conventions.log_base > 1.0)) throw std::invalid_argument("log base must be > 1");
  // glcm_features.comp runs ~3 x L x (offsets per matrix) loop iterations per invocation;
  // lavapipe silently stops a shader after 65,535 (host/texture/README.md).
  size_t per_matrix = options.average ? options.offsets.size() : 1;
  if (3 * size_t(levels) * per_matrix + 64 > kMaxLoopIterations) {
    throw std::invalid_argument(
        "glcm: " + std::to_string(per_matrix) + " offsets averaged at " + std::to_string(levels) +
        " levels exceed the feature pass's loop budget (" +
        std::to_string(kMaxLoopIterations / (3 * size_t(levels))) + " offsets at most)");
  }
  if (method_ == CountMethod::Rows) {
    rows_kernel_ =
        std::make_unique<Kernel>(ctx, "glcm_count_rows", std::array<uint32_t, 3>{kRowsGroup, 1, 1});
  }
  if (private_counts_) {
    private_kernel_ =
        std::make_unique<Kernel>(ctx, "glcm_count_private", std::array<uint32_t, 3>{8, 1, 1});
    if (bands_ > 1) {
      reduce_kernel_ =
          std::make_unique<Kernel>(ctx, "glcm_reduce_bands", std::array<uint32_t, 3>{256, 1, 1});
      bands_buf_ = std::make_unique<Buffer<uint32_t>>(ctx, counts_buf_.size() * bands_);
    }
  }
}

GlcmVulkan::~GlcmVulkan() = default;

void GlcmVulkan::poison_outputs() {
  ensure_matrices();
  matrices_buf_->fill_bytes(0xff);
  features_buf_.fill_bytes(0xff);
}

void GlcmVulkan::ensure_matrices() {
  if (matrices_buf_) return;
  size_t per_image = options_.average ? 1 : options_.offsets.size();
  matrices_buf_ = std::make_unique<Buffer<float>>(
      ctx_, chunk_images_ * per_image * size_t(levels_) * size_t(levels_));
}

void GlcmVulkan::record_chunk(CommandList& list, size_t first_image, size_t images,
                              bool with_matrices) {
  const uint32_t A = uint32_t(options_.offsets.size()), L = uint32_t(levels_);
  const uint32_t out = uint32_t(images * (options_.average ? 1 : A));
  list.begin_region("glcm_count");
  if (method_ == CountMethod::Rows) {
    list.fill(counts_buf_, 0u);
    list.dispatch(*rows_kernel_, {&levels_buf_, &offsets_buf_, &counts_buf_},
                  CountPrivatePush{uint32_t(width_), uint32_t(height_), uint32_t(images),
                                   uint32_t(first_image), L, A, row_bands_},
                  {row_bands_, A, uint32_t(images)});
  } else if (!private_counts_) {
    list.fill(counts_buf_, 0u);
    list.dispatch(count_kernel_, {&levels_buf_, &offsets_buf_, &counts_buf_},
                  CountPush{uint32_t(width_), uint32_t(height_), uint32_t(images),
                            uint32_t(first_image), L, A},
                  {uint32_t(width_), uint32_t(height_), uint32_t(images)});
  } else {
    Buffer<uint32_t>& target = bands_ > 1 ? *bands_buf_ : counts_buf_;
    list.fill(target, 0u);
    list.dispatch(*private_kernel_, {&levels_buf_, &offsets_buf_, &target},
                  CountPrivatePush{uint32_t(width_), uint32_t(height_), uint32_t(images),
                                   uint32_t(first_image), L, A, bands_},
                  {uint32_t(images) * A * bands_});
    if (bands_ > 1) {
      uint32_t per_image = A * L * L;
      list.dispatch(*reduce_kernel_, {bands_buf_.get(), &counts_buf_},
                    ReduceBandsPush{per_image, bands_, uint32_t(images)},
                    {per_image, uint32_t(images)});
    }
  }
  list.end_region();
  FeaturesPush push = features_push_;
  push.offset_count = A;
  push.symmetric = options_.symmetric;
  push.average = options_.average;
  push.first_matrix = uint32_t(first_image * (options_.average ? 1 : A));
  list.begin_region("glcm_features");
  list.dispatch_groups(features_kernel_, {&counts_buf_, &scale_buf_, &features_buf_}, push,
                       {out, 1, 1});
  list.end_region();
  if (with_matrices) {  // reads the counts only, so it may overlap the features pass
    list.concurrent();
    list.begin_region("glcm_normalize");
    list.dispatch(normalize_kernel_, {&counts_buf_, &scale_buf_, matrices_buf_.get()},
                  NormalizePush{L, A, out, options_.symmetric, options_.average}, {out * L * L});
    list.end_region();
  }
}

std::vector<float> GlcmVulkan::run(const LevelBatch& batch, Profiler* profiler,
                                   std::vector<float>* matrices) {
  if (batch.count != count_ || batch.height != height_ || batch.width != width_ ||
      batch.levels != levels_) {
    throw std::invalid_argument(
        "glcm: batch shape differs from the one the pipeline was built for");
  }
  validate(batch, options_);
  {
    Profiler::CpuScope s(profiler, "glcm_upload");
    levels_buf_.write_bytes(batch.pixels.data(), batch.pixels.size());
  }
  const size_t per_image = options_.average ? 1 : options_.offsets.size();
  const size_t LL = size_t(levels_) * size_t(levels_);
  if (matrices) {
    matrices->assign(matrices_ * LL, 0.0f);
    ensure_matrices();
  }
  if (!matrices) {  // every chunk in one submission
    list_.begin();
    for (size_t first = 0; first < count_; first += chunk_images_) {
      record_chunk(list_, first, std::min(chunk_images_, count_ - first), false);
    }
    list_.end();
    list_.run(profiler);
  } else {
    for (size_t first = 0; first < count_; first += chunk_images_) {
      size_t images = std::min(chunk_images_, count_ - first);
      list_.begin();
      record_chunk(list_, first, images, true);
      list_.end();
      list_.run(profiler);
      matrices_buf_->download(
          std::span<float>(matrices->data() + first * per_image * LL, images * per_image * LL));
    }
  }
  Profiler::CpuScope s(profiler, "glcm_download");
  return features_buf_.download();
}

std::vector<float> glcm_features_vulkan(Context& ctx, const LevelBatch& batch,
                                        const GlcmOptions& options, const Conventions& conventions,
                                        Profiler* profiler, std::vector<float>* matrices) {
  validate(batch, options);
  GlcmVulkan pipeline(ctx, batch.count, batch.height, batch.width, batch.levels, options,
                      conventions);
  return pipeline.run(batch, profiler, matrices);
}

}  // namespace vkt::texture
