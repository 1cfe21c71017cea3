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

// Branch-free neighbour count (the SIMD lanes of a CPU driver stay converged): out-of-grid
// neighbours are read at a clamped index and masked out.
uint count_fast(uint x, uint y, out uint degree) {
  uint packed = 0u;
  degree = 0u;
  bool has_up = y > 0u, has_down = y + 1u < pc.rows, has_left = x > 0u, has_right = x + 1u < pc.cols;
  uint row = y * pc.cols;
  uint up = has_up ? row - pc.cols : row, down = has_down ? row + pc.cols : row;
  uint left = has_left ? x - 1u : x, right = has_right ? x + 1u : x;
  bool eight = pc.eight != 0u;
  bool n[8] = bool[8](has_up, has_down, has_left, has_right, eight && has_up && has_left,
                      eight && has_up && has_right, eight && has_down && has_left, eight && has_down && has_right);
  uint idx[8] = uint[8](up + x, down + x, row + left, row + right, up + left, up + right, down + left, down + right);
  for (int k = 0; k < 8; ++k) {
    uint l = labels[idx[k]];
    packed += n[k] ? (1u << (8u * l)) : 0u;
    degree += n[k] ? 1u : 0u;
  }
  return packed;
}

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
    uint index = y * pc.cols + min(x, pc.cols - 1u);
    uint old = labels[index];
    uint degree;
    uint packed = count_fast(min(x, pc.cols - 1u), y, degree);
    uint next = gibbs_choose(packed, degree, ef[index], pc.alpha, pc.inv_t, philox_uniform(r[j]));
    if (x < pc.cols && old != kUnknown && next != old) {
      labels[index] = next;
      changed += 1u;
    }
  }
  if (pc.stop_threshold > 0u && changed > 0u) atomicAdd(counts[pc.sweep], changed);
}
