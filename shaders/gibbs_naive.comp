// SPDX-License-Identifier: Apache-2.0
#version 450
// The naive baseline kept for perf/bench_mrf.cpp: one invocation per cell over the whole grid,
// the cells of other colours return at once, a Philox draw per cell. Same numbers and the same
// labels as gibbs_chromatic.comp (it takes word (x/2) mod 4 of the block's draw).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define VKT_GIBBS_NEIGHBOURS
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 1) buffer Labels { uint labels[]; };
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint rows, cols, colour, sweep;
  uint seed, stream, eight, stop_threshold;
  float alpha, inv_t;
  uint stop_sweep;  // first sweep of this sweep's stop group (Schedule::stop_group_start)
} pc;

uint neighbour_label(uint index) { return labels[index]; }

void main() {
  if (pc.stop_threshold > 0u && pc.stop_sweep > 0u && counts[pc.stop_sweep - 1u] < pc.stop_threshold) return;
  uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
  if (x >= pc.cols || y >= pc.rows) return;
  uint colour = pc.eight != 0u ? (x & 1u) + 2u * (y & 1u) : ((x + y) & 1u);
  if (colour != pc.colour) return;
  uint index = y * pc.cols + x;
  uint old = labels[index];
  if (old == kUnknown) return;
  uint blocks_per_row = ((pc.cols + 1u) / 2u + 3u) / 4u;
  uint xx = x >> 1u;
  uvec4 r = philox4x32_10(uvec4(y * blocks_per_row + xx / 4u, pc.sweep, pc.colour, 0u), uvec2(pc.seed, pc.stream));
  uint degree;
  uint packed = count_neighbours(int(x), int(y), int(pc.rows), int(pc.cols), pc.eight != 0u, degree);
  uint next = gibbs_choose(packed, degree, ef[index], pc.alpha, pc.inv_t, philox_uniform(r[xx & 3u]));
  if (next != old) {
    labels[index] = next;
    if (pc.stop_threshold > 0u) atomicAdd(counts[pc.sweep], 1u);
  }
}
