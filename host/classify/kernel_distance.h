// SPDX-License-Identifier: Apache-2.0
// Kernel-distance pass: the one GPU pass behind the PNN (seed 002 Eq. 11, 14-15) and RBF-SVM
// prediction (libsvm's decision values). shaders/kernel_distance.comp; CPU reference in double.
//
// Q queries and R references of dimension D (<= kMaxDims); references are sorted into B blocks
// (classes), block b holding rows [block_start[b], block_start[b+1]). With a per-dimension
// scale s_d,
//   K(q, r) = exp(-sum_d ((x_qd - r_rd) s_d)^2).
// s_d = 1 / (sqrt(2) sigma_g) for the dimensions d of feature group g gives the PNN's Gaussian
// with one smoothing factor per group; s_d = sqrt(gamma) gives libsvm's RBF kernel.
//   LogSum:   out[q][b]    = log sum_{r in b} K(q, r)   (log-sum-exp shifted: never underflows)
//   Weighted: out[q][b][w] = sum_{r in b} coef[r][w] K(q, r),  w < W <= kMaxWeights
//
// Distance form: Direct sums (x - r)^2; Expansion computes |x|^2 + |r|^2 - 2 x.r clamped at 0.
// Direct is the default: on lavapipe it is as fast (perf/results/bench_classify.md and its
// history in git) and it has no cancellation: its error is a few ulp of the distance, while
// Expansion loses ~eps * |x|^2 absolutely, which for near neighbours (distance << |x|^2) is a
// large relative error in exactly the terms that dominate a PNN sum.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::classify {

inline constexpr uint32_t kMaxDims = 512;
inline constexpr uint32_t kMaxWeights = 15;  // MAXW in the shader: SVMs of up to 16 classes

enum class KernelMode : uint32_t { LogSum = 0, Weighted = 1 };
enum class DistanceForm : uint32_t { Direct = 0, Expansion = 1 };

struct KernelRefs {
  std::vector<float> data;  // R x dims, sorted by block
  uint32_t dims = 0;
  std::vector<uint32_t> block_start;  // B + 1 entries, block_start[0] = 0, last = R
  std::vector<float> coef;            // R x weights (Weighted only)
  uint32_t weights = 1;

  uint32_t rows() const { return dims ? uint32_t(data.size() / dims) : 0; }
  uint32_t blocks() const { return block_start.empty() ? 0 : uint32_t(block_start.size() - 1); }
  void check() const;  // throws std::invalid_argument on inconsistent sizes
};

// CPU reference (double): out laid out as the GPU's, Q x B x (Weighted ? W : 1).
std::vector<double> kernel_distance_cpu(std::span<const float> queries, const KernelRefs& refs,
                                        std::span<const float> scale, KernelMode mode);

// Push constants of shaders/kernel_distance.comp.
struct KernelDistancePush {
  uint32_t queries, dims, blocks, weights;
};
static_assert(sizeof(KernelDistancePush) == 16);

// References resident on the device (uploaded once, reused by every prediction / sweep point).
struct KernelRefsGpu {
  KernelRefsGpu(Context& ctx, const KernelRefs& refs);
  Buffer<float> data;
  Buffer<uint32_t> block_start;
  Buffer<float> coef;
  uint32_t dims, blocks, weights;
};

// The pipeline is specialised for one dimension and one weight count (so that its loops unroll):
// build one pass per model. Tiles hold TR = clamp(4096 / dims, 1, 64) references (<= 16 KiB).
class KernelDistancePass {
 public:
  KernelDistancePass(Context& ctx, KernelMode mode, uint32_t dims, uint32_t weights = 1,
                     DistanceForm form = DistanceForm::Direct);
  KernelDistancePass(Context& ctx, KernelMode mode, const KernelRefs& refs,
                     DistanceForm form = DistanceForm::Direct)
      : KernelDistancePass(ctx, mode, refs.dims, refs.weights, form) {}
  // Records one dispatch: queries (n x dims) against refs; out holds n x blocks x out_width().
  void record(CommandList& list, const Buffer<float>& queries, uint32_t n,
              const KernelRefsGpu& refs, const Buffer<float>& scale, Buffer<float>& out);
  uint32_t out_width(const KernelRefsGpu& refs) const {
    return mode_ == KernelMode::Weighted ? refs.weights : 1;
  }
  static constexpr uint32_t kLocalSize = 64;
  // QT in the shader: 32 queries per invocation for dims <= 32, halving as dims double, so that
  // each invocation's query registers stay <= 1024 floats (tuned on lavapipe; a discrete GPU
  // would want a smaller QT for occupancy). Each staged reference value is reused
  // QT times: on lavapipe every shared/storage load is a per-lane gather, so this reuse is what
  // makes the pass fast (perf/results/bench_classify.md).
  static uint32_t queries_per_invocation(uint32_t dims);

 private:
  KernelMode mode_;
  uint32_t dims_, weights_, qt_;
  std::unique_ptr<Kernel> kernel_;
};

// One-shot convenience: upload, run, download (float results, same layout as the CPU's).
std::vector<float> kernel_distance_vulkan(Context& ctx, std::span<const float> queries,
                                          const KernelRefs& refs, std::span<const float> scale,
                                          KernelMode mode, DistanceForm form = DistanceForm::Direct,
                                          Profiler* profiler = nullptr);

}  // namespace vkt::classify
