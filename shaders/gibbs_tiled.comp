// SPDX-License-Identifier: Apache-2.0
#version 450
// Several chromatic Gibbs sweeps in one dispatch, over tiles with halos (issue 20, item 4;
// host/mrf/README.md "Code paths, and a sweep design for launch-bound GPUs").
//
// Workgroup (tx, ty) owns the tile of cells x in [tx T, tx T + T), y in [ty T, ty T + T). It
// loads the labels and energies of the tile plus a halo (kHaloY rows above and below, kHaloX
// columns left and right; kHaloX = kHaloY rounded up to 8 so that a block of four cells of one
// colour, 8 columns, lines up with the grid's blocks) into shared memory, runs pc.sweeps sweeps
// of every colour on the whole loaded block, a workgroup barrier between colours, and writes
// back its tile only, to the other label buffer (ping-pong: the neighbouring workgroups still
// read the input). The block's outermost ring is never updated (its neighbours were not
// loaded); a wrong value travels at most one cell per colour, so after c colours x k sweeps
// the cells at least c k from the block's edge are exact, and kHaloY = c k keeps the tile
// exact. Halo cells are recomputed from the same inputs with the same Philox counters as by
// the workgroup that owns them, so every tile gets the labels of the sequential CPU sweep
// (host/mrf/gibbs.cpp), bit for bit.
//
// Numbers as gibbs_chromatic: the cells x = px + 8 bx + 2 j (j = 0..3) of one colour in row y
// use the four words of the Philox draw with counter (y B + bx, sweep, colour, 0),
// B = ceil(ceil(cols / 2) / 4), skipped when no cell of the block needs it; the weights by
// gibbs_weights_two_exp. One invocation updates such a block of four cells at a time.
//
// Changes: counts[s] += the cells of the tile that sweep s changed (tile cells only, so each
// cell is counted once). Workgroup 0 writes pc.marker to counts[pc.marker_slot]: after the
// list, it names the last dispatch that ran (gibbs_tiled_final copies its output back).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "gibbs_common.glsl"

layout(std430, binding = 0) readonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 1) readonly buffer LabelsIn { uint labels_in[]; };
layout(std430, binding = 2) writeonly buffer LabelsOut { uint labels_out[]; };
layout(std430, binding = 3) buffer Counts { uint counts[]; };
layout(std430, binding = 4) readonly buffer InvT { float inv_t[]; };  // 1 / T_s per sweep
layout(push_constant) uniform Push {
  uint rows, cols, first_sweep, sweeps;
  uint seed, stream, marker, marker_slot;
  float alpha;
  uint pad0, pad1, pad2;
} pc;

layout(constant_id = 3) const uint kTile = 16u;      // T, a multiple of 8
layout(constant_id = 4) const uint kHaloX = 8u;      // columns loaded left and right, multiple of 8
layout(constant_id = 5) const uint kHaloY = 8u;      // rows loaded above and below (c k, even)
layout(constant_id = 6) const uint kMaxSweeps = 2u;  // k: pc.sweeps <= k
layout(constant_id = 7) const uint kEight = 1u;      // 1: 8-neighbourhood (4 colours), 0: 4 (2)

const uint kWidth = kTile + 2u * kHaloX;
const uint kHeight = kTile + 2u * kHaloY;
const uint kCells = kWidth * kHeight;
const uint kAbsent = 4u;  // outside the grid: not a neighbour

shared uint lab[kCells];
shared float ef0[kCells];
shared float ef1[kCells];
shared float ef2[kCells];
shared uint changed[kMaxSweeps];

// Adds neighbour label l (if present) to the packed counts.
void add(inout uint packed, inout uint degree, uint l) {
  bool present = l < kAbsent;
  packed += present ? (1u << (8u * l)) : 0u;
  degree += present ? 1u : 0u;
}

void main() {
  const bool eight = kEight != 0u;
  const uint colours = eight ? 4u : 2u;
  const uint lid = gl_LocalInvocationIndex;
  const uint threads = gl_WorkGroupSize.x * gl_WorkGroupSize.y * gl_WorkGroupSize.z;
  const int tx0 = int(gl_WorkGroupID.x * kTile), ty0 = int(gl_WorkGroupID.y * kTile);
  const int gx0 = tx0 - int(kHaloX), gy0 = ty0 - int(kHaloY);  // gx0: a multiple of 8
  const int rows = int(pc.rows), cols = int(pc.cols);
  const uint blocks_per_row = ((pc.cols + 1u) / 2u + 3u) / 4u;

  for (uint i = lid; i < kCells; i += threads) {
    int gy = gy0 + int(i / kWidth), gx = gx0 + int(i % kWidth);
    bool inside = gx >= 0 && gx < cols && gy >= 0 && gy < rows;
    uint index = inside ? uint(gy * cols + gx) : 0u;
    vec4 e = inside ? ef[index] : vec4(0.0);
    lab[i] = inside ? labels_in[index] : kAbsent;
    ef0[i] = e.x;
    ef1[i] = e.y;
    ef2[i] = e.z;
  }
  if (lid < kMaxSweeps) changed[lid] = 0u;
  memoryBarrierShared();
  barrier();

  const uint units_per_row = kWidth / 8u;
  for (uint s = 0u; s < pc.sweeps; ++s) {
    const uint sweep = pc.first_sweep + s;
    const float it = inv_t[sweep];
    uint my_changes = 0u;
    for (uint colour = 0u; colour < colours; ++colour) {
      // 8-neighbourhood: the colour's rows are every other row (gy0 is even); 4: every row.
      const uint colour_rows = eight ? kHeight / 2u : kHeight;
      const uint units = colour_rows * units_per_row;
      for (uint u = lid; u < units; u += threads) {
        uint ub = u % units_per_row, ry = u / units_per_row;
        uint r = eight ? 2u * ry + (colour >> 1u) : ry;  // block row
        int y = gy0 + int(r);
        bool row_ok = r >= 1u && r + 2u <= kHeight && y >= 0 && y < rows;
        uint px = eight ? (colour & 1u) : ((colour + uint(y)) & 1u);
        int bx = (gx0 >> 3) + int(ub);  // the grid's block of these four cells
        vec3 w[4];
        uint old[4];
        bool need_u = false;
        for (uint j = 0u; j < 4u; ++j) {
          uint i = px + 8u * ub + 2u * j;  // block column
          int x = gx0 + int(i);
          bool cell_ok = row_ok && i >= 1u && i + 2u <= kWidth && x >= 0 && x < cols;
          uint at = r * kWidth + i;
          old[j] = cell_ok ? lab[at] : kUnknown;
          uint packed = 0u, degree = 0u;
          if (old[j] != kUnknown) {
            add(packed, degree, lab[at - kWidth]);
            add(packed, degree, lab[at + kWidth]);
            add(packed, degree, lab[at - 1u]);
            add(packed, degree, lab[at + 1u]);
            if (eight) {
              add(packed, degree, lab[at - kWidth - 1u]);
              add(packed, degree, lab[at - kWidth + 1u]);
              add(packed, degree, lab[at + kWidth - 1u]);
              add(packed, degree, lab[at + kWidth + 1u]);
            }
          }
          vec4 e = old[j] != kUnknown ? vec4(ef0[at], ef1[at], ef2[at], 0.0) : vec4(0.0);
          w[j] = gibbs_weights_two_exp(packed, degree, e, pc.alpha, it);
          uint nonzero = uint(w[j].x > 0.0) + uint(w[j].y > 0.0) + uint(w[j].z > 0.0);
          need_u = need_u || (old[j] != kUnknown && nonzero > 1u);
        }
        uvec4 rnd = uvec4(0u);
        if (need_u) {
          rnd = philox4x32_10(uvec4(uint(y) * blocks_per_row + uint(bx), sweep, colour, 0u),
                              uvec2(pc.seed, pc.stream));
        }
        for (uint j = 0u; j < 4u; ++j) {
          if (old[j] == kUnknown) continue;
          uint next = gibbs_pick(w[j], philox_uniform(rnd[j]));
          if (next == old[j]) continue;
          uint i = px + 8u * ub + 2u * j;
          lab[r * kWidth + i] = next;
          int x = gx0 + int(i);
          bool in_tile = x >= tx0 && x < tx0 + int(kTile) && y >= ty0 && y < ty0 + int(kTile);
          my_changes += in_tile ? 1u : 0u;
        }
      }
      memoryBarrierShared();
      barrier();
    }
    if (my_changes > 0u) atomicAdd(changed[s], my_changes);
  }
  memoryBarrierShared();
  barrier();

  for (uint i = lid; i < kTile * kTile; i += threads) {
    int gy = ty0 + int(i / kTile), gx = tx0 + int(i % kTile);
    if (gx < cols && gy < rows) {
      labels_out[uint(gy * cols + gx)] = lab[(uint(gy - gy0)) * kWidth + uint(gx - gx0)];
    }
  }
  if (lid < pc.sweeps && changed[lid] > 0u) atomicAdd(counts[pc.first_sweep + lid], changed[lid]);
  if (lid == 0u && gl_WorkGroupID.x == 0u && gl_WorkGroupID.y == 0u) counts[pc.marker_slot] = pc.marker;
}
