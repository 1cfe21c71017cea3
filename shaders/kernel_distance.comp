// SPDX-License-Identifier: Apache-2.0
#version 450
// Kernel-distance pass (host/classify/kernel_distance.h): for every query q and every reference
// block b (a class; references are sorted by block), over the references r of the block:
//   K(q, r) = exp(-sum_d ((x_qd - r_rd) * scale_d)^2)
// scale_d = 1 / (sqrt(2) sigma_g(d)) gives the PNN's Gaussian with one sigma per feature group
// (seed 002 Eq. 14-15); scale_d = sqrt(gamma) gives libsvm's RBF kernel.
//   MODE 0 (PNN):  out[q][b] = log sum_r K(q, r), kept as a running max + shifted sum (log-sum-exp)
//                  so that far queries do not underflow to 0.
//   MODE 1 (SVM):  out[q][b][w] = sum_r coef[r][w] K(q, r), w < WEIGHTS (libsvm's sv_coef, transposed).
// One workgroup: QT x local_size_x queries (QT per invocation, strided by the local size)
// against one block. Tiles of TR references are staged (pre-scaled) in shared memory; each
// staged value is then used for QT queries. DIMS, WEIGHTS and TR are specialization constants so
// that the loops over dimensions and weights unroll and the per-query state stays in registers
// (lavapipe otherwise turns indexed private arrays into scratch memory).
// EXPANSION 0: squared distance from direct differences; 1: |x|^2 + |r|^2 - 2 x.r clamped at 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint MODE = 0;
layout(constant_id = 4) const uint EXPANSION = 0;
layout(constant_id = 5) const uint DIMS = 16;
layout(constant_id = 6) const uint WEIGHTS = 1;
layout(constant_id = 7) const uint TR = 32;
layout(constant_id = 8) const uint QT = 4;  // queries per invocation (the host keeps QT x DIMS <= 1024)

layout(std430, binding = 0) readonly buffer Queries { float queries[]; };     // Q x D
layout(std430, binding = 1) readonly buffer Refs { float refs[]; };           // R x D
layout(std430, binding = 2) readonly buffer Scale { float scale[]; };         // D
layout(std430, binding = 3) readonly buffer BlockStart { uint block_start[]; };  // B + 1
layout(std430, binding = 4) readonly buffer Coef { float coef[]; };           // R x W (MODE 1)
layout(std430, binding = 5) writeonly buffer Out { float result[]; };         // Q x B x W
layout(push_constant) uniform Push {
  uint queries;
  uint dims;  // == DIMS (checked on the host)
  uint blocks;
  uint weights;  // == WEIGHTS in MODE 1, 1 otherwise
} pc;

shared float tile[TR * DIMS];
shared float tile_norm[TR];

void main() {
  const uint WG = gl_WorkGroupSize.x;
  uint lid = gl_LocalInvocationID.x;
  uint qbase = gl_WorkGroupID.x * WG * QT + lid;
  uint b = gl_WorkGroupID.y;
  uint r_begin = block_start[b], r_end = block_start[b + 1];

  float xq[QT][DIMS];
  float qnorm[QT];
  float run_max[QT];  // MODE 0: running max of -dist
  float run_sum[QT];  // MODE 0: sum of exp(-dist - run_max)
  float sums[QT][WEIGHTS];
  for (uint i = 0; i < QT; ++i) {
    uint q = min(qbase + i * WG, pc.queries - 1);
    qnorm[i] = 0.0;
    for (uint d = 0; d < DIMS; ++d) {
      xq[i][d] = queries[q * DIMS + d] * scale[d];
      qnorm[i] += xq[i][d] * xq[i][d];
    }
    run_max[i] = -1.0 / 0.0;
    run_sum[i] = 0.0;
    for (uint w = 0; w < WEIGHTS; ++w) sums[i][w] = 0.0;
  }

  for (uint r0 = r_begin; r0 < r_end; r0 += TR) {
    uint valid = min(TR, r_end - r0);
    barrier();  // the previous tile is no longer read
    for (uint e = lid; e < TR * DIMS; e += WG) {
      uint d = e % DIMS;
      tile[e] = e < valid * DIMS ? refs[r0 * DIMS + e] * scale[d] : 0.0;
    }
    barrier();
    if (EXPANSION == 1) {
      for (uint r = lid; r < TR; r += WG) {
        float n = 0.0;
        for (uint d = 0; d < DIMS; ++d) n += tile[r * DIMS + d] * tile[r * DIMS + d];
        tile_norm[r] = n;
      }
      barrier();
    }
    float tile_sums[QT][WEIGHTS];  // MODE 1: per-tile partial sums, then added to the totals
    for (uint i = 0; i < QT; ++i)
      for (uint w = 0; w < WEIGHTS; ++w) tile_sums[i][w] = 0.0;
    for (uint r = 0; r < valid; ++r) {
      float c[WEIGHTS];  // MODE 1: this reference's coefficients, loaded once for QT queries
      for (uint w = 0; w < WEIGHTS; ++w) c[w] = MODE == 1 ? coef[(r0 + r) * WEIGHTS + w] : 0.0;
      float acc[QT];
      for (uint i = 0; i < QT; ++i) acc[i] = 0.0;
      for (uint d = 0; d < DIMS; ++d) {
        float t = tile[r * DIMS + d];
        for (uint i = 0; i < QT; ++i) {
          if (EXPANSION == 1) {
            acc[i] += xq[i][d] * t;
          } else {
            float diff = xq[i][d] - t;
            acc[i] += diff * diff;
          }
        }
      }
      for (uint i = 0; i < QT; ++i) {
        float dist = EXPANSION == 1 ? max(qnorm[i] + tile_norm[r] - 2.0 * acc[i], 0.0) : acc[i];
        if (MODE == 0) {
          float v = -dist;
          if (v > run_max[i]) {  // rare after the first references: one exp per reference
            run_sum[i] *= exp(run_max[i] - v);
            run_max[i] = v;
          }
          run_sum[i] += exp(v - run_max[i]);
        } else {
          float k = exp(-dist);
          for (uint w = 0; w < WEIGHTS; ++w) tile_sums[i][w] += c[w] * k;
        }
      }
    }
    if (MODE == 1) {  // two-level summation: rounding grows with TR + R/TR, not R
      for (uint i = 0; i < QT; ++i)
        for (uint w = 0; w < WEIGHTS; ++w) sums[i][w] += tile_sums[i][w];
    }
  }

  for (uint i = 0; i < QT; ++i) {
    uint q = qbase + i * WG;
    if (q >= pc.queries) continue;
    if (MODE == 0) {
      result[q * pc.blocks + b] = run_sum[i] > 0.0 ? run_max[i] + log(run_sum[i]) : -1.0 / 0.0;
    } else {
      for (uint w = 0; w < WEIGHTS; ++w) result[(q * pc.blocks + b) * WEIGHTS + w] = sums[i][w];
    }
  }
}
