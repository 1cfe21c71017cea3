// SPDX-License-Identifier: Apache-2.0
#version 450
// Per-point labels, step 3 of 3: four points per invocation, one label byte each, packed into
// one word (point 4w + k in byte k). The height h = z - G compares with each band without
// overflow: (z - G <= t) == (G > INT_MAX - t || z <= G + t) for t >= 0.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "point_labels.glsl"

layout(std430, binding = 0) readonly buffer Points { vec4 points[]; };
layout(std430, binding = 1) readonly buffer Labels { uint labels[]; };
layout(std430, binding = 2) readonly buffer Ground { int ground[]; };
layout(std430, binding = 3) writeonly buffer Packed { uint packed_labels[]; };

bool within(int z, int g, int t) { return g > 0x7fffffff - t || z <= g + t; }

uint label_point(uint i) {
  vec3 p = points[i].xyz;
  if (isnan(p.x) || isinf(p.x) || isnan(p.y) || isinf(p.y) || isnan(p.z) || isinf(p.z))
    return 255u;
  int z;
  uint cell = point_cell(p, z);
  if (cell == 0xffffffffu) return 4u;
  int g = ground[2 * cell];
  if (!within(z, g, pc.overhead)) return 3u;
  uint cls = labels[cell] & 3u;
  if (cls <= 1u) return within(z, g, pc.ground) ? cls : 2u;
  return (ground[2 * cell + 1] != 0 && within(z, g, pc.foot)) ? 1u : 2u;
}

void main() {
  uint w = gl_GlobalInvocationID.x;
  uint first = 4u * w;
  if (first >= pc.points) return;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k)
    if (first + k < pc.points) word |= label_point(first + k) << (8u * k);
  packed_labels[w] = word;
}
