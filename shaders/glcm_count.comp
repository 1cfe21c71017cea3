// SPDX-License-Identifier: Apache-2.0
#version 450
// GLCM counting (host/texture/glcm_vulkan.cpp): one invocation per reference pixel of one image,
// one atomic increment per offset whose neighbour lies inside the image. Counts are raw
// (not symmetrised, not normalised); glcm_normalize.comp does both.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Levels { uint packed_levels[]; };  // 4 levels per word
layout(std430, binding = 1) readonly buffer Offsets { ivec2 offsets[]; };     // (dx, dy)
layout(std430, binding = 2) buffer Counts { uint counts[]; };  // [image - first_image][offset][L][L]
layout(push_constant) uniform Push {
  uint width;
  uint height;
  uint images;       // images in this chunk
  uint first_image;  // index of the chunk's first image in the batch
  uint levels;
  uint offset_count;
} pc;

uint level_at(uint pixel) { return (packed_levels[pixel >> 2] >> ((pixel & 3u) * 8u)) & 0xffu; }

void main() {
  uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y, n = gl_GlobalInvocationID.z;
  if (x >= pc.width || y >= pc.height || n >= pc.images) return;
  uint image_base = (pc.first_image + n) * pc.width * pc.height;
  uint i = level_at(image_base + y * pc.width + x);
  uint LL = pc.levels * pc.levels;
  for (uint a = 0; a < pc.offset_count; ++a) {
    ivec2 o = offsets[a];
    int xx = int(x) + o.x, yy = int(y) + o.y;
    if (xx < 0 || yy < 0 || xx >= int(pc.width) || yy >= int(pc.height)) continue;
    uint j = level_at(image_base + uint(yy) * pc.width + uint(xx));
    atomicAdd(counts[(n * pc.offset_count + a) * LL + i * pc.levels + j], 1u);
  }
}
