// SPDX-License-Identifier: Apache-2.0
#version 450
// One colour of one Gibbs sweep, updated in place (000 Sec. IV-C, chromatic form): with an
// 8-neighbourhood colour = (x mod 2) + 2 (y mod 2), with a 4-neighbourhood colour = (x + y)
// mod 2; cells of one colour are never neighbours, so they are updated in parallel exactly
// as a sequential sweep in colour order would. host/mrf/gibbs.cpp has the same loop on the CPU.
//
// Layout for speed on CPU drivers and GPUs alike: labels are bytes, 4 per word, row pitch
// ceil(cols / 4) words (gibbs_pack / gibbs_unpack convert). One invocation updates the four
// cells x = px + 8 bx + 2 j (j = 0..3) of its colour in row y: they lie in words 2 bx and
// 2 bx + 1 of the row, and their neighbours in words 2 bx - 1 .. 2 bx + 2 of rows y - 1, y,
// y + 1: twelve word loads for four cells. The invocation owns the colour's bytes of words
// 2 bx and 2 bx + 1 (no other invocation of this dispatch writes them; the other bytes are
// not written by anyone during the dispatch), so it writes whole words.
// The four cells use the four words of one Philox draw, counter (y * B + bx, sweep, colour, 0),
// B = ceil(ceil(cols / 2) / 4); the draw is skipped when no cell of the block needs it
// (all weights but one are 0: the label does not depend on u).
//
// With an 8-neighbourhood each colour has its own pipeline (specialization constant 3 =
// the colour): the cell's byte positions in the loaded window are then compile-time
// constants. llvmpipe runs every line of a shader for every invocation (masked, no branch
// skipped), so what is folded away at pipeline creation is what makes it faster.
// The dispatch is one-dimensional over the colour's blocks, row after row (specialization
// constant 4 = B, the blocks per row, so that the division folds into a multiplication):
// a 2-D dispatch rounds each row of B blocks up to whole workgroups, and llvmpipe runs those
// idle invocations in full (25 blocks in 32 invocations at 200 columns).
//
// Early stop inside one submission: counts[s] collects the cells changed in sweep s; when
// stop_threshold > 0 and counts[sweep - 1] < stop_threshold, the sweep does nothing (and so
// do all later ones, whose counts stay 0).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 1) buffer Packed { uint packed_labels[]; };
layout(std430, binding = 2) buffer Counts { uint counts[]; };
layout(push_constant) uniform Push {
  uint rows, cols, colour, sweep;
  uint seed, stream, eight, stop_threshold;
  float alpha, inv_t;
  uint stop_sweep;  // first sweep of this sweep's stop group (Schedule::stop_group_start)
} pc;
// 0..3: this pipeline updates that colour of an 8-neighbourhood (pc.colour and pc.eight are
// then not read); 4: colour and neighbourhood from the push constants.
layout(constant_id = 3) const uint kFixedColour = 4u;
// ceil(ceil(cols / 2) / 4): the blocks of one colour in one row (the host sets it from pc.cols).
layout(constant_id = 4) const uint kBlocksPerRow = 1u;

// Byte of column 8 bx - 4 + i (i in 0..15) from the four words w[0..3] of one row.
uint byte_of(uvec4 w, uint i) { return (w[i >> 2u] >> (8u * (i & 3u))) & 255u; }

uvec4 load_row(uint y, uint first_word, uint pitch) {
  uvec4 w;
  for (uint k = 0u; k < 4u; ++k) {
    uint word = first_word + k;  // first_word = 2 bx - 1 (wraps to ~0 at bx = 0: masked)
    w[k] = word < pitch ? packed_labels[y * pitch + word] : 0x03030303u;
  }
  return w;
}

void main() {
  if (pc.stop_threshold > 0u && pc.stop_sweep > 0u && counts[pc.stop_sweep - 1u] < pc.stop_threshold) return;
  const uint blocks_per_row = kBlocksPerRow;
  uint bx = gl_GlobalInvocationID.x % blocks_per_row, ry = gl_GlobalInvocationID.x / blocks_per_row;
  const bool fixed_colour = kFixedColour < 4u;
  uint colour = fixed_colour ? kFixedColour : pc.colour;
  bool eight = fixed_colour || pc.eight != 0u;
  uint y = eight ? 2u * ry + (colour >> 1u) : ry;
  if (y >= pc.rows) return;
  uint px = eight ? (colour & 1u) : ((colour + y) & 1u);
  uint pitch = (pc.cols + 3u) / 4u;
  bool has_up = y > 0u, has_down = y + 1u < pc.rows;
  uint first = 2u * bx - 1u;
  uvec4 mid = load_row(y, first, pitch);
  uvec4 up = load_row(has_up ? y - 1u : y, first, pitch);
  uvec4 down = load_row(has_down ? y + 1u : y, first, pitch);

  vec3 w[4];
  uint old[4];
  bool need_u = false;
  for (uint j = 0u; j < 4u; ++j) {
    uint x = px + 8u * bx + 2u * j;
    uint i = 4u + px + 2u * j;  // byte index of the cell in the loaded window
    old[j] = x < pc.cols ? byte_of(mid, i) : kUnknown;
    bool has_left = x > 0u, has_right = x + 1u < pc.cols;
    uint packed = 0u, degree = 0u;
    // Counts per label, 8 bits each: neighbour (dx, dy) present -> add 1 << (8 label).
    if (has_up) {
      packed += 1u << (8u * byte_of(up, i));
      degree += 1u;
    }
    if (has_down) {
      packed += 1u << (8u * byte_of(down, i));
      degree += 1u;
    }
    if (has_left) {
      packed += 1u << (8u * byte_of(mid, i - 1u));
      degree += 1u;
    }
    if (has_right) {
      packed += 1u << (8u * byte_of(mid, i + 1u));
      degree += 1u;
    }
    if (eight) {
      if (has_up && has_left) { packed += 1u << (8u * byte_of(up, i - 1u)); degree += 1u; }
      if (has_up && has_right) { packed += 1u << (8u * byte_of(up, i + 1u)); degree += 1u; }
      if (has_down && has_left) { packed += 1u << (8u * byte_of(down, i - 1u)); degree += 1u; }
      if (has_down && has_right) { packed += 1u << (8u * byte_of(down, i + 1u)); degree += 1u; }
    }
    vec4 e = old[j] != kUnknown ? ef[y * pc.cols + x] : vec4(0.0);
    w[j] = gibbs_weights_two_exp(packed, degree, e, pc.alpha, pc.inv_t);
    uint nonzero = uint(w[j].x > 0.0) + uint(w[j].y > 0.0) + uint(w[j].z > 0.0);
    need_u = need_u || (old[j] != kUnknown && nonzero > 1u);
  }
  uvec4 r = uvec4(0u);
  if (need_u) r = philox4x32_10(uvec4(y * blocks_per_row + bx, pc.sweep, colour, 0u), uvec2(pc.seed, pc.stream));

  uint word0 = mid[1], word1 = mid[2];  // words 2 bx and 2 bx + 1
  uint changed = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    if (old[j] == kUnknown) continue;
    uint next = gibbs_pick(w[j], philox_uniform(r[j]));
    if (next == old[j]) continue;
    changed += 1u;
    uint shift = 8u * ((px + 2u * j) & 3u);
    uint mask = ~(255u << shift);
    if (j < 2u) {
      word0 = (word0 & mask) | (next << shift);
    } else {
      word1 = (word1 & mask) | (next << shift);
    }
  }
  if (changed > 0u) {
    if (word0 != mid[1]) packed_labels[y * pitch + 2u * bx] = word0;
    if (word1 != mid[2]) packed_labels[y * pitch + 2u * bx + 1u] = word1;
    if (pc.stop_threshold > 0u) atomicAdd(counts[pc.sweep], changed);
  }
}
