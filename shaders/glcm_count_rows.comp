// SPDX-License-Identifier: Apache-2.0
#version 450
// GLCM counting for CPU devices (lavapipe), host/texture/glcm_vulkan.cpp: invocation (band b,
// offset a, image n) walks the rows of band b of image n and counts the pairs of offset a into
// the matrix of (n, a) with integer atomics; the workgroup's invocations are bands of the same
// matrix, so concurrently running workgroups (other CPU threads) work on other matrices and
// never contend for a cache line. Levels are read four at a time (one word of the packed
// image per four pixels, shifted into place for unaligned neighbours), so per pair the loop
// does about half a load and one atomic. The matrices are zeroed by a fill before; counts are
// raw (symmetrisation and normalisation happen in glcm_features.comp / glcm_normalize.comp).
// lavapipe stops a shader after 65,535 loop iterations (all loops together): the host sizes the
// bands so that rows + pixels / 4 stays below 60,000 per invocation.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Levels { uint packed_levels[]; };  // 4 levels per word, padded by 2 words
layout(std430, binding = 1) readonly buffer Offsets { ivec2 offsets[]; };     // (dx, dy)
layout(std430, binding = 2) buffer Counts { uint counts[]; };  // [image - first_image][offset][L][L]
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint images;       // images in this chunk
  uint first_image;  // index of the chunk's first image in the batch
  uint levels;
  uint offset_count;
  uint bands;        // row bands per (image, offset)
} pc;

// Four consecutive levels starting at byte `shift` (0, 8, 16, 24) of word lo.
uint four_levels(uint lo, uint hi, uint shift) { return shift == 0u ? lo : (lo >> shift) | (hi << (32u - shift)); }

void main() {
  uint b = gl_GlobalInvocationID.x, a = gl_GlobalInvocationID.y, n = gl_GlobalInvocationID.z;
  if (b >= pc.bands || a >= pc.offset_count || n >= pc.images) return;
  uint L = pc.levels;
  uint hist = (n * pc.offset_count + a) * L * L;
  ivec2 o = offsets[a];
  // Reference pixels whose neighbour lies inside the image: rows y_lo..y_hi-1, columns x_lo..x_hi-1.
  int y_lo = max(0, -o.y), y_hi = int(pc.height) - max(0, o.y);
  int x_lo = max(0, -o.x), x_hi = int(pc.width) - max(0, o.x);
  uint rows = uint(max(0, y_hi - y_lo)), run = uint(max(0, x_hi - x_lo));
  uint r0 = uint(y_lo) + rows * b / pc.bands, r1 = uint(y_lo) + rows * (b + 1u) / pc.bands;
  uint image_base = (pc.first_image + n) * pc.width * pc.height;
  int shift = o.y * int(pc.width) + o.x;
  for (uint y = r0; y < r1; ++y) {
    uint p = image_base + y * pc.width + uint(x_lo), q = uint(int(p) + shift);
    uint wp = p >> 2, wq = q >> 2, sp = (p & 3u) * 8u, sq = (q & 3u) * 8u;
    uint lo_p = packed_levels[wp], lo_q = packed_levels[wq];
    for (uint c = 0; c < run; c += 4u) {
      ++wp;
      ++wq;
      uint hi_p = packed_levels[wp], hi_q = packed_levels[wq];
      uint vi = four_levels(lo_p, hi_p, sp), vj = four_levels(lo_q, hi_q, sq);
      lo_p = hi_p;
      lo_q = hi_q;
      atomicAdd(counts[hist + (vi & 0xffu) * L + (vj & 0xffu)], 1u);
      if (c + 1u < run) atomicAdd(counts[hist + ((vi >> 8) & 0xffu) * L + ((vj >> 8) & 0xffu)], 1u);
      if (c + 2u < run) atomicAdd(counts[hist + ((vi >> 16) & 0xffu) * L + ((vj >> 16) & 0xffu)], 1u);
      if (c + 3u < run) atomicAdd(counts[hist + (vi >> 24) * L + (vj >> 24)], 1u);
    }
  }
}
