#version 450
// Kernel-distance pass (host/classify/kernel_distance.h): for every query q and every reference
// block b (a class; references are sorted by block), over the references r of the block:
//   K(q, r) = exp(-sum_d ((x_qd - r_rd) * scale_d)^2)
// scale_d = 1 / (sqrt(2) sigma_g(d)) gives the PNN's Gaussian with one sigma per feature group
// (seed 002 Eq. 14-15); scale_d = sqrt(gamma) gives libsvm's RBF kernel.
//   MODE 0 (PNN):  out[q][b] = log sum_r K(q, r), kept as a running max + shifted sum (log-sum-exp)
//                  so that far queries do not underflow to 0.
//   MODE 1 (SVM):  out[q][b][w] = sum_r coef[r][w] K(q, r), w < W (libsvm's sv_coef, transposed).
// One workgroup: local_size_x queries (one per invocation) against one block; reference tiles
// of TR x DC values are staged in shared memory, dimensions in chunks of DC.
// EXPANSION 0: squared distance from direct differences; 1: |x|^2 + |r|^2 - 2 x.r clamped at 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(constant_id = 3) const uint MODE = 0;
layout(constant_id = 4) const uint EXPANSION = 0;

#define TR 32
#define DC 8
#define MAXW 15

layout(std430, binding = 0) readonly buffer Queries { float queries[]; };     // Q x D
layout(std430, binding = 1) readonly buffer Refs { float refs[]; };           // R x D
layout(std430, binding = 2) readonly buffer Scale { float scale[]; };         // D
layout(std430, binding = 3) readonly buffer BlockStart { uint block_start[]; };  // B + 1
layout(std430, binding = 4) readonly buffer Coef { float coef[]; };           // R x W (MODE 1)
layout(std430, binding = 5) writeonly buffer Out { float result[]; };         // Q x B x max(W,1)
layout(push_constant) uniform Push {
  uint queries;
  uint dims;
  uint blocks;
  uint weights;  // W (MODE 1), 1 otherwise
} pc;

shared float tile[TR][DC];
shared float tile_norm[TR];

void main() {
  uint lid = gl_LocalInvocationID.x;
  uint q = gl_WorkGroupID.x * gl_WorkGroupSize.x + lid;
  uint b = gl_WorkGroupID.y;
  bool in_range = q < pc.queries;
  uint qrow = (in_range ? q : 0) * pc.dims;
  uint r_begin = block_start[b], r_end = block_start[b + 1];
  uint tile_elems = TR * DC;

  float run_max = -1.0 / 0.0;  // MODE 0: running max of -dist
  float run_sum = 0.0;         // MODE 0: sum of exp(-dist - run_max)
  float sums[MAXW];            // MODE 1
  for (uint w = 0; w < MAXW; ++w) sums[w] = 0.0;
  float qnorm = 0.0;
  bool qnorm_done = false;

  for (uint r0 = r_begin; r0 < r_end; r0 += TR) {
    float acc[TR];
    for (uint r = 0; r < TR; ++r) acc[r] = 0.0;
    if (EXPANSION == 1) {
      barrier();
      if (lid < TR) tile_norm[lid] = 0.0;
    }
    for (uint d0 = 0; d0 < pc.dims; d0 += DC) {
      barrier();
      for (uint e = lid; e < tile_elems; e += gl_WorkGroupSize.x) {
        uint r = e / DC, d = e % DC;
        uint rr = r0 + r, dd = d0 + d;
        tile[r][d] = (rr < r_end && dd < pc.dims) ? refs[rr * pc.dims + dd] * scale[dd] : 0.0;
      }
      barrier();
      float xq[DC];
      for (uint d = 0; d < DC; ++d) {
        uint dd = d0 + d;
        xq[d] = dd < pc.dims ? queries[qrow + dd] * scale[dd] : 0.0;
      }
      if (EXPANSION == 1) {
        if (lid < TR) {
          float n = 0.0;
          for (uint d = 0; d < DC; ++d) n += tile[lid][d] * tile[lid][d];
          tile_norm[lid] += n;
        }
        if (!qnorm_done) for (uint d = 0; d < DC; ++d) qnorm += xq[d] * xq[d];
        for (uint r = 0; r < TR; ++r)
          for (uint d = 0; d < DC; ++d) acc[r] += xq[d] * tile[r][d];
      } else {
        for (uint r = 0; r < TR; ++r)
          for (uint d = 0; d < DC; ++d) {
            float diff = xq[d] - tile[r][d];
            acc[r] += diff * diff;
          }
      }
    }
    qnorm_done = true;
    if (EXPANSION == 1) {
      barrier();  // tile_norm complete
      for (uint r = 0; r < TR; ++r) acc[r] = max(qnorm + tile_norm[r] - 2.0 * acc[r], 0.0);
    }
    uint valid = min(uint(TR), r_end - r0);
    if (MODE == 0) {
      float tile_max = -1.0 / 0.0;
      for (uint r = 0; r < valid; ++r) tile_max = max(tile_max, -acc[r]);
      float new_max = max(run_max, tile_max);
      float s = run_sum * exp(run_max - new_max);
      for (uint r = 0; r < valid; ++r) s += exp(-acc[r] - new_max);
      run_sum = s;
      run_max = new_max;
    } else {
      for (uint r = 0; r < valid; ++r) {
        float k = exp(-acc[r]);
        uint crow = (r0 + r) * pc.weights;
        for (uint w = 0; w < pc.weights; ++w) sums[w] += coef[crow + w] * k;
      }
    }
  }

  if (!in_range) return;
  if (MODE == 0) {
    result[q * pc.blocks + b] = run_sum > 0.0 ? run_max + log(run_sum) : -1.0 / 0.0;
  } else {
    uint base = (q * pc.blocks + b) * pc.weights;
    for (uint w = 0; w < pc.weights; ++w) result[base + w] = sums[w];
  }
}
