#version 450
// Binning, step 2 of 3: exclusive prefix sum of the per-cell counts -> offsets[0..cells]. One workgroup: each invocation scans a contiguous chunk
// sequentially, the chunk totals are scanned in shared memory (no subgroup size assumed).
// The counts are reset to zero once read, so the next scan needs no separate clearing command.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) buffer Counts { uint counts[]; };
layout(std430, binding = 1) writeonly buffer Offsets { uint offsets[]; };
layout(push_constant) uniform Push {
  uint points;
  uint cells_per_side;
  float half_extent;
  float inv_cell;
} pc;

shared uint chunk_total[1024];

void main() {
  uint t = gl_LocalInvocationID.x, threads = gl_WorkGroupSize.x;
  uint cells = pc.cells_per_side * pc.cells_per_side;
  uint chunk = (cells + threads - 1) / threads;
  uint first = min(t * chunk, cells), last = min(first + chunk, cells);
  uint sum = 0;
  for (uint c = first; c < last; ++c) sum += counts[c];
  chunk_total[t] = sum;
  barrier();
  // Hillis-Steele inclusive scan of the chunk totals.
  for (uint d = 1; d < threads; d <<= 1) {
    uint add = t >= d ? chunk_total[t - d] : 0u;
    barrier();
    chunk_total[t] += add;
    barrier();
  }
  uint running = chunk_total[t] - sum;  // exclusive
  for (uint c = first; c < last; ++c) {
    offsets[c] = running;
    running += counts[c];
    counts[c] = 0u;
  }
  if (t == threads - 1) offsets[cells] = chunk_total[t];
}
