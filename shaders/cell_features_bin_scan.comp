#version 450
// Binning, step 2 of 3: exclusive prefix sum of the per-cell counts, each rounded up to a
// multiple of 4 so that every cell's points start on a 32-byte boundary (cell_features reads
// 4 packed points per load) -> offs[cell] = (first slot, count). One workgroup: each
// invocation scans a contiguous chunk of groups of 4 cells (uvec4 loads and stores), the chunk
// totals are scanned in shared memory. The counts are reset to zero once read, so the next
// scan needs no clearing command. The counts buffer is padded to a multiple of 4 cells.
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

shared uint chunk_total[1024];

uint pad4(uint n) { return (n + 3u) & ~3u; }

void main() {
  uint t = gl_LocalInvocationID.x, threads = gl_WorkGroupSize.x;
  uint cells = pc.cells_per_side * pc.cells_per_side;
  uint groups = (cells + 3u) / 4u;
  uint chunk = (groups + threads - 1u) / threads;
  uint first = min(t * chunk, groups), last = min(first + chunk, groups);
  uint sum = 0u;
  for (uint q = first; q < last; ++q) {
    uvec4 c = counts4[q];
    sum += pad4(c.x) + pad4(c.y) + pad4(c.z) + pad4(c.w);
  }
  chunk_total[t] = sum;
  barrier();
  // Hillis-Steele inclusive scan of the chunk totals.
  for (uint d = 1u; d < threads; d <<= 1) {
    uint add = t >= d ? chunk_total[t - d] : 0u;
    barrier();
    chunk_total[t] += add;
    barrier();
  }
  uint run = chunk_total[t] - sum;  // exclusive
  for (uint q = first; q < last; ++q) {
    uvec4 c = counts4[q];
    uint s0 = run, s1 = s0 + pad4(c.x), s2 = s1 + pad4(c.y), s3 = s2 + pad4(c.z);
    run = s3 + pad4(c.w);
    offs4[2u * q] = uvec4(s0, c.x, s1, c.y);
    offs4[2u * q + 1u] = uvec4(s2, c.z, s3, c.w);
    counts4[q] = uvec4(0u);
  }
}
