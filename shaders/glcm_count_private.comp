// SPDX-License-Identifier: Apache-2.0
#version 450
// GLCM counting without atomics, for CPU devices (lavapipe), where an atomic costs ~17 cycles
// per lane and few long-running invocations are cheap: invocation g = ((image n x bands + band
// b) x offsets + offset a), eight to a workgroup, owns the histogram of offset a over the rows
// of band b of image n (zeroed by a fill before) and counts serially into it. With one band per
// image it writes the final counts directly; with several, glcm_reduce_bands.comp sums the
// bands. Levels are read four at a time (one word of the packed image per four pixels, shifted
// into place for unaligned neighbours). lavapipe stops a shader after 65,535 loop iterations
// (all loops together): the host sizes the bands so that rows + rows x ceil(run / 4) stays below
// 60,000 per invocation. (host/texture/glcm_vulkan.cpp picks this pass, glcm_count_rows.comp
// or glcm_count.comp.)
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Levels { uint packed_levels[]; };  // 4 levels per word, padded by 2 words
layout(std430, binding = 1) readonly buffer Offsets { ivec2 offsets[]; };     // (dx, dy)
layout(std430, binding = 2) buffer Counts { uint counts[]; };  // [image - first][band][offset][L][L]
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint images;       // images in this chunk
  uint first_image;  // index of the chunk's first image in the batch
  uint levels;
  uint offset_count;
  uint bands;        // row bands per image
} pc;

// Four consecutive levels starting at byte `shift` (0, 8, 16, 24) of word lo.
uint four_levels(uint lo, uint hi, uint shift) { return shift == 0u ? lo : (lo >> shift) | (hi << (32u - shift)); }

void main() {
  uint g = gl_GlobalInvocationID.x, A = pc.offset_count;
  uint n = g / (A * pc.bands), r = g - n * A * pc.bands, b = r / A, a = r - b * A;
  if (n >= pc.images) return;
  uint L = pc.levels;
  uint hist = ((n * pc.bands + b) * A + a) * L * L;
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
      counts[hist + (vi & 0xffu) * L + (vj & 0xffu)] += 1u;
      if (c + 1u < run) counts[hist + ((vi >> 8) & 0xffu) * L + ((vj >> 8) & 0xffu)] += 1u;
      if (c + 2u < run) counts[hist + ((vi >> 16) & 0xffu) * L + ((vj >> 16) & 0xffu)] += 1u;
      if (c + 3u < run) counts[hist + (vi >> 24) * L + (vj >> 24)] += 1u;
    }
  }
}
