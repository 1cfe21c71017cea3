// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   kernel_distance  kernel values between every query and every reference row
#include "host/classify/kernel_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace vkt::classify {

void KernelRefs::check() const {
  if (dims == 0 || dims > kMaxDims)
    throw std::invalid_argument("kernel distance: dimension " + std::to_string(dims) +
                                " outside 1.." + std::to_string(kMaxDims));
  if (data.size() % dims) throw std::invalid_argument("kernel distance: reference data not R x D");
  if (block_start.size() < 2 || block_start.front() != 0 || block_start.back() != rows() ||
      !std::is_sorted(block_start.begin(), block_start.end()))
    throw std::invalid_argument("kernel distance: block_start must rise from 0 to R");
  if (weights == 0 || weights > kMaxWeights)
    throw std::invalid_argument("kernel distance: weights per reference outside 1.." +
                                std::to_string(kMaxWeights));
  if (!coef.empty() && coef.size() != size_t(rows()) * weights)
    throw std::invalid_argument("kernel distance: coefficients not R x W");
}

std::vector<double> kernel_distance_cpu(std::span<const float> queries, const KernelRefs& refs,
                                        std::span<const float> scale, KernelMode mode) {
  refs.check();
  const size_t D = refs.dims, B = refs.blocks();
  if (queries.size() % D || scale.size() != D)
    throw std::invalid_argument("kernel distance: queries or scale do not match the dimension");
  const size_t Q = queries.size() / D;
  const size_t W = mode == KernelMode::Weighted ? refs.weights : 1;
  if (mode == KernelMode::Weighted && refs.coef.empty())
    throw std::invalid_argument("kernel distance: weighted mode needs coefficients");
  std::vector<double> out(Q * B * W, 0.0);
  std::vector<double> neg_dist;
  for (size_t q = 0; q < Q; ++q) {
    const float* x = &queries[q * D];
    for (size_t b = 0; b < B; ++b) {
      neg_dist.clear();
      for (uint32_t r = refs.block_start[b]; r < refs.block_start[b + 1]; ++r) {
        const float* y = &refs.data[size_t(r) * D];
        double d2 = 0;
        for (size_t d = 0; d < D; ++d) {
          double diff = (double(x[d]) - double(y[d])) * double(scale[d]);
          d2 += diff * diff;
        }
        if (mode == KernelMode::LogSum) {
          neg_dist.push_back(-d2);
        } else {
          double k = std::exp(-d2);
          for (size_t w = 0; w < W; ++w)
            out[(q * B + b) * W + w] += refs.coef[size_t(r) * W + w] * k;
        }
      }
      if (mode == KernelMode::LogSum) {
        if (neg_dist.empty()) {
          out[q * B + b] = -std::numeric_limits<double>::infinity();
          continue;
        }
        double m = *std::max_element(neg_dist.begin(), neg_dist.end()), s = 0;
        for (double v : neg_dist) s += std::exp(v - m);
        out[q * B + b] = m + std::log(s);
      }
    }
  }
  return out;
}

namespace {
std::vector<float> coef_or_dummy(const KernelRefs& refs) {
  return refs.coef.empty() ? std::vector<float>{0.0f} : refs.coef;
}
}  // namespace

KernelRefsGpu::KernelRefsGpu(Context& ctx, const KernelRefs& refs)
    : data(ctx, std::span<const float>(refs.data)),
      block_start(ctx, std::span<const uint32_t>(refs.block_start)),
      coef(ctx, std::span<const float>(coef_or_dummy(refs))),
      dims(refs.dims),
      blocks(refs.blocks()),
      weights(refs.weights) {
  refs.check();
}

KernelDistancePass::KernelDistancePass(Context& ctx, KernelMode mode, uint32_t dims,
                                       uint32_t weights, DistanceForm form)
    : mode_(mode), dims_(dims), weights_(mode == KernelMode::Weighted ? weights : 1) {
  if (dims == 0 || dims > kMaxDims || weights_ == 0 || weights_ > kMaxWeights)
    throw std::invalid_argument("kernel distance: dimension or weight count out of range");
  uint32_t tile_refs = std::clamp<uint32_t>(4096 / dims, 1, 64);
  qt_ = queries_per_invocation(dims);
  kernel_ = std::make_unique<Kernel>(
      ctx, "kernel_distance", std::array<uint32_t, 3>{kLocalSize, 1, 1},
      std::vector<uint32_t>{uint32_t(mode), uint32_t(form), dims, weights_, tile_refs, qt_});
}

uint32_t KernelDistancePass::queries_per_invocation(uint32_t dims) {
  uint32_t qt = 32;
  while (qt > 1 && qt * dims > 1024) qt /= 2;
  return qt;
}

void KernelDistancePass::record(CommandList& list, const Buffer<float>& queries, uint32_t n,
                                const KernelRefsGpu& refs, const Buffer<float>& scale,
                                Buffer<float>& out) {
  if (n == 0) return;
  if (refs.dims != dims_ || out_width(refs) != weights_)
    throw std::invalid_argument(
        "kernel distance: pass built for another dimension or weight count");
  if (queries.size() < size_t(n) * refs.dims || scale.size() < refs.dims ||
      out.size() < size_t(n) * refs.blocks * out_width(refs))
    throw std::invalid_argument("kernel distance: buffer sizes do not match the problem");
  const uint32_t per_group = kLocalSize * qt_;
  uint32_t groups_x = (n + per_group - 1) / per_group;
  list.dispatch_groups(
      *kernel_, {&queries, &refs.data, &scale, &refs.block_start, &refs.coef, &out},
      KernelDistancePush{n, refs.dims, refs.blocks, out_width(refs)}, {groups_x, refs.blocks, 1});
}

std::vector<float> kernel_distance_vulkan(Context& ctx, std::span<const float> queries,
                                          const KernelRefs& refs, std::span<const float> scale,
                                          KernelMode mode, DistanceForm form, Profiler* profiler) {
  refs.check();
  if (queries.size() % refs.dims || scale.size() != refs.dims)
    throw std::invalid_argument("kernel distance: queries or scale do not match the dimension");
  if (mode == KernelMode::Weighted && refs.coef.empty())
    throw std::invalid_argument("kernel distance: weighted mode needs coefficients");
  uint32_t n = uint32_t(queries.size() / refs.dims);
  KernelDistancePass pass(ctx, mode, refs, form);
  KernelRefsGpu gpu_refs(ctx, refs);
  Buffer<float> bq(ctx, queries), bs(ctx, scale);
  Buffer<float> out(ctx, size_t(n) * gpu_refs.blocks * pass.out_width(gpu_refs));
  CommandList list(ctx);
  list.begin();
  list.begin_region("kernel_distance");
  pass.record(list, bq, n, gpu_refs, bs, out);
  list.end_region();
  list.end();
  list.run(profiler);
  return out.download();
}

}  // namespace vkt::classify
