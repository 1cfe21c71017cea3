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
  for (int y = r0; y < r1; ++y) {
    uint row = image_base + uint(y) * pc.width;
    for (int x = x_lo; x < x_hi; ++x) {
      uint p = row + uint(x);
      uint i = level_at(p), j = level_at(uint(int(p) + shift));
      counts[hist + i * L + j] += 1u;
    }
  }
}
