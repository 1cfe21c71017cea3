#version 450
// GLCM counting without atomics, for CPU devices (lavapipe), where atomics are slow and a few
// long-running invocations are cheap: invocation (offset a, band b, image n) owns the histogram
// of offset a over the rows of band b of image n (zeroed by a fill before) and counts serially
// into it without atomics. (Clearing it in the shader itself lost counts on lavapipe at 256
// levels, so the host fills it.) With
// one band per image it writes the final counts directly; with several, glcm_reduce_bands.comp
// sums the bands. (host/texture/glcm_vulkan.cpp picks this pass or glcm_count.comp.)
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Levels { uint packed_levels[]; };  // 4 levels per word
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

uint level_at(uint pixel) { return (packed_levels[pixel >> 2] >> ((pixel & 3u) * 8u)) & 0xffu; }

void main() {
  uint a = gl_GlobalInvocationID.x, b = gl_GlobalInvocationID.y, n = gl_GlobalInvocationID.z;
  if (a >= pc.offset_count || b >= pc.bands || n >= pc.images) return;
  uint L = pc.levels, LL = L * L;
  uint hist = ((n * pc.bands + b) * pc.offset_count + a) * LL;
  ivec2 o = offsets[a];
  // Reference pixels whose neighbour lies inside the image: rows y0..y1, columns x0..x1.
  int y_lo = max(0, -o.y), y_hi = int(pc.height) - max(0, o.y);
  int x_lo = max(0, -o.x), x_hi = int(pc.width) - max(0, o.x);
  int rows = max(0, y_hi - y_lo);
  int r0 = y_lo + int(uint(rows) * b / pc.bands), r1 = y_lo + int(uint(rows) * (b + 1u) / pc.bands);
  uint image_base = (pc.first_image + n) * pc.width * pc.height;
  int shift = o.y * int(pc.width) + o.x;
  // Four pairs per iteration: lavapipe's loop limit counts the inner loop's iterations over the
  // whole invocation, so unrolling lets one invocation count 4 x 60,000 pairs.
  for (int y = r0; y < r1; ++y) {
    uint row = image_base + uint(y) * pc.width;
    int x = x_lo;
    for (; x + 3 < x_hi; x += 4) {
      uint p = row + uint(x), q = uint(int(p) + shift);
      uint i0 = level_at(p), i1 = level_at(p + 1u), i2 = level_at(p + 2u), i3 = level_at(p + 3u);
      uint j0 = level_at(q), j1 = level_at(q + 1u), j2 = level_at(q + 2u), j3 = level_at(q + 3u);
      counts[hist + i0 * L + j0] += 1u;
      counts[hist + i1 * L + j1] += 1u;
      counts[hist + i2 * L + j2] += 1u;
      counts[hist + i3 * L + j3] += 1u;
    }
    for (; x < x_hi; ++x) {
      uint p = row + uint(x);
      counts[hist + level_at(p) * L + level_at(uint(int(p) + shift))] += 1u;
    }
  }
}
