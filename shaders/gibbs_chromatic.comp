#version 450
// One colour of one Gibbs sweep, updated in place (000 Sec. IV-C, chromatic form): with an
// 8-neighbourhood colour = (x mod 2) + 2 (y mod 2), with a 4-neighbourhood colour = (x + y)
// mod 2; cells of one colour are never neighbours, so they are updated in parallel exactly
// as a sequential sweep in colour order would. One invocation updates four consecutive cells
// of its colour in one row (x = px + 2 (4 bx + j), j = 0..3) with the four words of one
// Philox draw, counter (y * blocks_per_row + bx, sweep, colour, 0). host/mrf/gibbs.cpp has
// the same loop on the CPU.
//
// Early stop inside one submission: counts[s] collects the cells changed in sweep s; when
// stop_threshold > 0 and counts[sweep - 1] < stop_threshold, the sweep does nothing (and so
// do all later ones, whose counts stay 0).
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
} pc;

uint neighbour_label(uint index) { return labels[index]; }

void main() {
  if (pc.stop_threshold > 0u && pc.sweep > 0u && counts[pc.sweep - 1u] < pc.stop_threshold) return;
  uint bx = gl_GlobalInvocationID.x, ry = gl_GlobalInvocationID.y;
  uint blocks_per_row = ((pc.cols + 1u) / 2u + 3u) / 4u;
  uint y = pc.eight != 0u ? 2u * ry + (pc.colour >> 1u) : ry;
  if (bx >= blocks_per_row || y >= pc.rows) return;
  uint px = pc.eight != 0u ? (pc.colour & 1u) : ((pc.colour + y) & 1u);
  uvec4 r = philox4x32_10(uvec4(y * blocks_per_row + bx, pc.sweep, pc.colour, 0u), uvec2(pc.seed, pc.stream));
  uint changed = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    uint x = px + 2u * (4u * bx + j);
    if (x >= pc.cols) break;
    uint index = y * pc.cols + x;
    uint old = labels[index];
    if (old == kUnknown) continue;
    uint degree;
    uint packed = count_neighbours(int(x), int(y), int(pc.rows), int(pc.cols), pc.eight != 0u, degree);
    uint next = gibbs_choose(packed, degree, ef[index], pc.alpha, pc.inv_t, philox_uniform(r[j]));
    if (next != old) {
      labels[index] = next;
      changed += 1u;
    }
  }
  if (pc.stop_threshold > 0u && changed > 0u) atomicAdd(counts[pc.sweep], changed);
}
