// SPDX-License-Identifier: Apache-2.0
#version 450
// The synchronous variant (000 Sec. IV-B: every cell updated from one snapshot of the grid per
// sweep): reads labels_in, writes every cell of labels_out; the host ping-pongs the two.
// Draw: counter (y * ceil(cols / 4) + x / 4, sweep, 4, 0), word x mod 4. Once the early stop
// has fired, a sweep copies labels_in to labels_out unchanged.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define VKT_GIBBS_NEIGHBOURS
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 1) readonly buffer LabelsIn { uint labels_in[]; };
layout(std430, binding = 2) writeonly buffer LabelsOut { uint labels_out[]; };
layout(std430, binding = 3) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint rows, cols, colour, sweep;
  uint seed, stream, eight, stop_threshold;
  float alpha, inv_t;
  uint stop_sweep;  // first sweep of this sweep's stop group (Schedule::stop_group_start)
} pc;

uint neighbour_label(uint index) { return labels_in[index]; }

void main() {
  uint x = gl_GlobalInvocationID.x, y = gl_GlobalInvocationID.y;
  if (x >= pc.cols || y >= pc.rows) return;
  uint index = y * pc.cols + x;
  uint old = labels_in[index];
  bool stopped = pc.stop_threshold > 0u && pc.stop_sweep > 0u && counts[pc.stop_sweep - 1u] < pc.stop_threshold;
  if (old == kUnknown || stopped) {
    labels_out[index] = old;
    return;
  }
  uvec4 r = philox4x32_10(uvec4(y * ((pc.cols + 3u) / 4u) + x / 4u, pc.sweep, 4u, 0u), uvec2(pc.seed, pc.stream));
  uint degree;
  uint packed = count_neighbours(int(x), int(y), int(pc.rows), int(pc.cols), pc.eight != 0u, degree);
  uint next = gibbs_choose(packed, degree, ef[index], pc.alpha, pc.inv_t, philox_uniform(r[x & 3u]));
  labels_out[index] = next;
  if (next != old && pc.stop_threshold > 0u) atomicAdd(counts[pc.sweep], 1u);
}
