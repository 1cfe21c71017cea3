// The body of cell_features_bin_scan.comp and cell_features_bin_scan_i32.comp (VKT_SCAN_WORK:
// the int32-pair path's variant, which also resets the occupied-cell list that
// cell_features_i32_moments fills: work = (0 workgroups, 1, 1, 0 cells)).
#ifndef VKT_CELL_FEATURES_BIN_SCAN_GLSL
#define VKT_CELL_FEATURES_BIN_SCAN_GLSL

layout(std430, binding = 0) buffer Counts { uvec4 counts4[]; };
layout(std430, binding = 1) writeonly buffer Offsets { uvec4 offs4[]; };  // 2 cells per uvec4
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

#ifdef VKT_SCAN_WORK
layout(std430, binding = 2) writeonly buffer Work { uvec4 work; };
#endif

shared uint chunk_total[1024];

uint pad4(uint n) { return (n + 3u) & ~3u; }

void main() {
  uint t = gl_LocalInvocationID.x, threads = gl_WorkGroupSize.x;
  uint cells = pc.cells_per_side * pc.cells_per_side;
  uint groups = (cells + 3u) / 4u;
  uint chunk = (groups + threads - 1u) / threads;
  uint first = min(t * chunk, groups), last = min(first + chunk, groups);
#ifdef VKT_SCAN_WORK
  if (t == 0u) work = uvec4(0u, 1u, 1u, 0u);
#endif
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
#endif
