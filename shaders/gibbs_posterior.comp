// SPDX-License-Identifier: Apache-2.0
#version 450
// The posterior counts (host/mrf/gibbs.h, posterior_counts_cpu): one colour of one chromatic
// sweep of the chain at the final temperature, one invocation per cell of the colour
// (x = px + 2 xx in row y), then the cell's new label counted: counts[3 i + label]. Each cell
// is written by its own invocation only, so no atomics. The draw is word xx mod 4 of the
// Philox counter (y * B + xx / 4, sweep, colour, 0), B = ceil(ceil(cols / 2) / 4), as in
// gibbs_chromatic and the CPU sweeps: same labels, same counts.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define VKT_GIBBS_NEIGHBOURS
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 1) buffer Labels { uint labels[]; };
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint rows, cols, colour, sweep;
  uint seed, stream, eight;
  float alpha, inv_t;
} pc;

uint neighbour_label(uint index) { return labels[index]; }

void main() {
  uint xx = gl_GlobalInvocationID.x, ry = gl_GlobalInvocationID.y;
  bool eight = pc.eight != 0u;
  uint y = eight ? 2u * ry + (pc.colour >> 1u) : ry;
  if (y >= pc.rows) return;
  uint px = eight ? (pc.colour & 1u) : ((pc.colour + y) & 1u);
  uint x = px + 2u * xx;
  if (x >= pc.cols) return;
  uint index = y * pc.cols + x;
  uint old = labels[index];
  if (old == kUnknown) return;
  uint blocks_per_row = ((pc.cols + 1u) / 2u + 3u) / 4u;
  uvec4 r = philox4x32_10(uvec4(y * blocks_per_row + xx / 4u, pc.sweep, pc.colour, 0u), uvec2(pc.seed, pc.stream));
  uint degree;
  uint packed = count_neighbours(int(x), int(y), int(pc.rows), int(pc.cols), eight, degree);
  uint next = gibbs_choose(packed, degree, ef[index], pc.alpha, pc.inv_t, philox_uniform(r[xx & 3u]));
  labels[index] = next;
  counts[index * 3u + next] += 1u;
}
