// SPDX-License-Identifier: Apache-2.0
#version 450
// Binning, step 2 of 3: exclusive prefix sum of the per-cell counts, each rounded up to a
// multiple of 4 so that every cell's points start on a 32-byte boundary (cell_features reads
// 4 packed points per load) -> offs[cell] = (first slot, count). One workgroup: each
// invocation scans a contiguous chunk of groups of 4 cells (uvec4 loads and stores), the chunk
// totals are scanned in shared memory. The counts are reset to zero once read, so the next
// scan needs no clearing command. The counts buffer is padded to a multiple of 4 cells.
//
// cell_features_bin_scan_i32, the int32-pair path's variant (MomentPath::Int32Pairs), also lists
// the occupied cells in cell order, list[k] = the k-th occupied cell, and writes work =
// (workgroups of 64 listed cells, 1, 1, listed cells): the counts of the indirect dispatches of
// cell_features_i32 and cell_features_step_i32.
// vkt-shader-variant cell_features_bin_scan_i32 -DVKT_INT32_PAIRS
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) buffer Counts { uvec4 counts4[]; };
layout(std430, binding = 1) writeonly buffer Offsets { uvec4 offs4[]; };  // 2 cells per uvec4
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

#ifdef VKT_INT32_PAIRS
layout(std430, binding = 2) writeonly buffer Work { uvec4 work; };
layout(std430, binding = 3) writeonly buffer List { uint list[]; };
shared uint chunk_occupied[1024];
#endif

shared uint chunk_total[1024];

uint pad4(uint n) { return (n + 3u) & ~3u; }
uint occupied4(uvec4 c) { return (c.x != 0u ? 1u : 0u) + (c.y != 0u ? 1u : 0u) + (c.z != 0u ? 1u : 0u) + (c.w != 0u ? 1u : 0u); }

void main() {
  uint t = gl_LocalInvocationID.x, threads = gl_WorkGroupSize.x;
  uint cells = pc.cells_per_side * pc.cells_per_side;
  uint groups = (cells + 3u) / 4u;
  uint chunk = (groups + threads - 1u) / threads;
  uint first = min(t * chunk, groups), last = min(first + chunk, groups);
  uint sum = 0u;
#ifdef VKT_INT32_PAIRS
  uint occ = 0u;
#endif
  for (uint q = first; q < last; ++q) {
    uvec4 c = counts4[q];
    sum += pad4(c.x) + pad4(c.y) + pad4(c.z) + pad4(c.w);
#ifdef VKT_INT32_PAIRS
    occ += occupied4(c);
#endif
  }
  chunk_total[t] = sum;
#ifdef VKT_INT32_PAIRS
  chunk_occupied[t] = occ;
#endif
  barrier();
  // Hillis-Steele inclusive scan of the chunk totals.
  for (uint d = 1u; d < threads; d <<= 1) {
    uint add = t >= d ? chunk_total[t - d] : 0u;
#ifdef VKT_INT32_PAIRS
    uint add_occ = t >= d ? chunk_occupied[t - d] : 0u;
#endif
    barrier();
    chunk_total[t] += add;
#ifdef VKT_INT32_PAIRS
    chunk_occupied[t] += add_occ;
#endif
    barrier();
  }
  uint run = chunk_total[t] - sum;  // exclusive
#ifdef VKT_INT32_PAIRS
  uint occ_run = chunk_occupied[t] - occ;
  if (t == threads - 1u) {
    uint listed = chunk_occupied[t];
    work = uvec4((listed + 63u) / 64u, 1u, 1u, listed);
  }
#endif
  for (uint q = first; q < last; ++q) {
    uvec4 c = counts4[q];
    uint s0 = run, s1 = s0 + pad4(c.x), s2 = s1 + pad4(c.y), s3 = s2 + pad4(c.z);
    run = s3 + pad4(c.w);
    offs4[2u * q] = uvec4(s0, c.x, s1, c.y);
    offs4[2u * q + 1u] = uvec4(s2, c.z, s3, c.w);
    counts4[q] = uvec4(0u);
#ifdef VKT_INT32_PAIRS
    // cells 4q .. 4q + 3 (the padding cells past the grid have count 0)
    if (c.x != 0u) list[occ_run++] = 4u * q;
    if (c.y != 0u) list[occ_run++] = 4u * q + 1u;
    if (c.z != 0u) list[occ_run++] = 4u * q + 2u;
    if (c.w != 0u) list[occ_run++] = 4u * q + 3u;
#endif
  }
}
