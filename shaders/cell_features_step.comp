// SPDX-License-Identifier: Apache-2.0
#version 450
// The neighbourhood features of every cell (2-D dispatch, x = column, y = row; zeros for an
// empty cell), from ext = (min Z, max Z, mean bits, -) of cell_features and the row minima of
// cell_features_rowmin:
//   5 max_step: the largest |mean_height difference| to an occupied 8-neighbour (0 without
//     one). Taken as max(hi - h, h - lo), hi and lo the largest and smallest mean over the
//     occupied cells of the 3 x 3 block (the cell itself included, which adds |h - h| = 0):
//     float subtraction is monotonic, so this is exactly the CPU's maximum of |mean - h|.
//   6 height_above_ground: (the cell's max Z - the lowest min Z over the occupied cells of the
//     (2R+1) x (2R+1) window centred on it) * 2^-20 m: the column minimum of the row minima.
//   7 height_above_neighbours: (the cell's max Z - the mean min Z of its occupied 8-neighbours
//     inside the grid) * 2^-20 m, 0 without one; the sum is an exact 64-bit integer.
//   9 remission_neighbourhood: the block's remission sums (ext.w) over its counts (feature 0).
//   10 range: the host's table (cell_range), copied.
//   11 height_above_local_ground: mean - the mean min Z of the window's low cells.
//   12 height_above_sloped_ground: mean - half the lowest sum of the min Z of two occupied
//     cells opposite each other about the cell in the window (the cell with itself first).
//   13 count_ratio: count x the host's per-scan count scale (one float product).
// Exact: the same operations as add_neighbourhood in host/grid/cell_features.cpp.
//
// cell_features_step_i32, for devices without shaderInt64 and shaderFloat64: over the occupied
// cells that cell_features_bin_scan_i32 listed (1-D indirect dispatch over the list;
// cell_features_i32_clear wrote zeros for the empty cells), the 64-bit sum as a word pair and
// the double operations in soft_f64.glsl (correctly rounded, so the CPU's bits; the lean sf_*_n
// forms: every operand and result here is zero or a normal double). Feature 6 needs no double
// there: the difference is an exact integer in [0, 2^32), and so is the CPU's double
// difference; times 2^-20 it is exact too, so one correctly rounded conversion to float gives
// its bits.
// vkt-shader-variant cell_features_step_i32 -DVKT_INT32_PAIRS
#extension GL_GOOGLE_include_directive : require
#ifndef VKT_INT32_PAIRS
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#endif
#include "common.glsl"
#include "cell_feature_count.glsl"
#ifdef VKT_INT32_PAIRS
#include "soft_f64.glsl"
#endif

// Features: this pass writes 5, 6, 7, 9, 10, 11, 12, 13 of its cell and reads the count (0) of the
// cells around, which no invocation writes here.
layout(std430, binding = 0) buffer Features { float features[]; };
layout(std430, binding = 1) readonly buffer Ext { ivec4 ext[]; };
layout(std430, binding = 2) readonly buffer RowMin { int rowmin[]; };
layout(std430, binding = 3) readonly buffer Range { float range_of[]; };  // per cell (host)
#ifdef VKT_INT32_PAIRS
layout(std430, binding = 4) readonly buffer Work { uint work[4]; };  // work[3]: listed cells
layout(std430, binding = 5) readonly buffer List { uint list[]; };   // the occupied cells
layout(std430, binding = 6) readonly buffer Scale { float count_scale[]; };  // per cell (host)
#else
layout(std430, binding = 4) readonly buffer Scale { float count_scale[]; };  // per cell (host)
#endif
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  uint remission;  // 1: the scan has remission; 0: remission_neighbourhood is NaN
  uint band_z;     // kLocalGroundBand in units of 2^-20 m
} pc;

#ifdef VKT_INT32_PAIRS
// A two's complement 64-bit sum as a (low, high) word pair.
#define Sum64 uvec2
void add_signed(inout uvec2 a, int b) {
  uint c;
  a.x = uaddCarry(a.x, uint(b), c);
  a.y += c + (b < 0 ? 0xffffffffu : 0u);
}
// This invocation's cell: the i-th listed one (false past the list).
bool this_cell(int n, out int row, out int col) {
  uint i = gl_GlobalInvocationID.x;
  if (i >= work[3]) return false;
  int cell = int(list[i]);
  row = cell / n;
  col = cell - row * n;
  return true;
}
// (max Z - ground) * 2^-20 and (max Z - nsum / ncnt) * 2^-20 as the CPU computes them in double.
float above_ground(int zmax, int ground) {
  return float(uint(zmax) - uint(ground)) * (1.0 / 1048576.0);
}
float above_mean(int zmax, uvec2 nsum, int ncnt) {
  const uvec2 hz = uvec2(0u, 0x3eb00000u);  // 2^-20
  // |result| is 0 or in [2^-45, 2^12]: a normal float
  return sf_to_f32_n(sf_mul_n(
      sf_sub_n(sf_from_i32_n(zmax), sf_div(sf_from_i64_n(nsum), sf_from_i32_n(ncnt))), hz));
}
// remission_neighbourhood: double(sum R) / double(count) * (1 / 255) (count >= 1).
float block_remission(uint sr, uint cnt) {
  const uvec2 one = uvec2(0u, 0x3ff00000u);
  uvec2 k = sf_div(one, sf_from_i32_n(255));
  return sf_to_f32_n(sf_mul_n(sf_div(sf_from_i64_n(uvec2(sr, 0u)), sf_from_i64_n(uvec2(cnt, 0u))), k));
}
// height_above_local_ground: double(mean) - double(gsum) / double(gcnt) * 2^-20 (gcnt >= 1).
float above_local_ground(float mean, uvec2 gsum, int gcnt) {
  const uvec2 hz = uvec2(0u, 0x3eb00000u);  // 2^-20
  uvec2 level = sf_mul_n(sf_div(sf_from_i64_n(gsum), sf_from_i32_n(gcnt)), hz);
  return sf_to_f32_n(sf_sub_n(sf_from_f32(mean), level));
}
// a + b as a word pair, and a < b of two such (signed: high words signed, low unsigned).
uvec2 pair_sum(int a, int b) {
  uvec2 s = uvec2(0u);
  add_signed(s, a);
  add_signed(s, b);
  return s;
}
bool less64(uvec2 a, uvec2 b) {
  return int(a.y) < int(b.y) || (a.y == b.y && a.x < b.x);
}
#else
#define Sum64 int64_t
void add_signed(inout int64_t a, int b) { a += int64_t(b); }
int64_t pair_sum(int a, int b) { return int64_t(a) + int64_t(b); }
bool less64(int64_t a, int64_t b) { return a < b; }
// This invocation's cell: 2-D over the grid, x = column, y = row (false outside it).
bool this_cell(int n, out int row, out int col) {
  col = int(gl_GlobalInvocationID.x);
  row = int(gl_GlobalInvocationID.y);
  return col < n && row < n;
}
float above_ground(int zmax, int ground) {
  return float((double(zmax) - double(ground)) * (1.0LF / 1048576.0LF));
}
float above_mean(int zmax, int64_t nsum, int ncnt) {
  precise double above = (double(zmax) - double(nsum) / double(ncnt)) * (1.0LF / 1048576.0LF);
  return float(above);
}
float block_remission(uint sr, uint cnt) {
  precise double k = 1.0LF / double(255u);
  precise double m = double(sr) / double(cnt) * k;
  return float(m);
}
float above_local_ground(float mean, int64_t gsum, int gcnt) {
  precise double level = double(gsum) / double(gcnt) * (1.0LF / 1048576.0LF);
  precise double above = double(mean) - level;
  return float(above);
}
#endif

void main() {
  const float inf = uintBitsToFloat(0x7f800000u);
  int n = int(pc.cells_per_side), R = pc.ground_r;
  int row, col;
  if (!this_cell(n, row, col)) return;
  int cell = row * n + col;
  ivec4 e = ext[cell];
  float h = intBitsToFloat(e.z);
  float f5 = 0.0, f6 = 0.0, f7 = 0.0, f9 = 0.0, f10 = 0.0, f11 = 0.0, f12 = 0.0, f13 = 0.0;
  if (h != inf) {  // occupied (always, for a listed cell)
    float lo = h, hi = h;
    Sum64 nsum = Sum64(0);  // feature 7: the occupied 8-neighbours' min Z (not the clamped repeats)
    int ncnt = 0;
    int cl = max(col - 1, 0), cr = min(col + 1, n - 1);
    bool left = col > 0, right = col + 1 < n;
    for (int d = -1; d <= 1; ++d) {
      int r = clamp(row + d, 0, n - 1);  // clamped indices repeat a cell of the block: harmless for 5
      bool inside = row + d >= 0 && row + d < n;
      float m0 = intBitsToFloat(ext[r * n + cl].z), m1 = intBitsToFloat(ext[r * n + col].z),
            m2 = intBitsToFloat(ext[r * n + cr].z);
      int z0 = ext[r * n + cl].x, z1 = ext[r * n + col].x, z2 = ext[r * n + cr].x;
      if (m0 != inf) lo = min(lo, m0), hi = max(hi, m0);
      if (m1 != inf) lo = min(lo, m1), hi = max(hi, m1);
      if (m2 != inf) lo = min(lo, m2), hi = max(hi, m2);
      if (inside && left && m0 != inf) add_signed(nsum, z0), ++ncnt;
      if (inside && d != 0 && m1 != inf) add_signed(nsum, z1), ++ncnt;
      if (inside && right && m2 != inf) add_signed(nsum, z2), ++ncnt;
    }
    int ground = 0x7fffffff;
    for (int d = -R; d <= R; ++d) ground = min(ground, rowmin[clamp(row + d, 0, n - 1) * n + col]);
    f5 = max(hi - h, h - lo);
    f6 = above_ground(e.y, ground);
    if (ncnt > 0) f7 = above_mean(e.y, nsum, ncnt);
    // 9: the remission sums and counts of the 3 x 3 block inside the grid (exact: < 2^32).
    uint bsum = 0u, bcnt = 0u;
    for (int r = max(row - 1, 0); r <= min(row + 1, n - 1); ++r)
      for (int c = max(col - 1, 0); c <= min(col + 1, n - 1); ++c) {
        bsum += uint(ext[r * n + c].w);
        bcnt += uint(features[uint(r * n + c) * F]);
      }
    f9 = pc.remission != 0u ? block_remission(bsum, bcnt) : uintBitsToFloat(0x7fc00000u);
    f10 = range_of[cell];
    // 11: the mean min Z of the window's low cells (min Z within the band of the window's
    // lowest, which every cell of the window is at or above: the difference is exact unsigned).
    Sum64 gsum = Sum64(0);
    int gcnt = 0;
    for (int r = max(row - R, 0); r <= min(row + R, n - 1); ++r)
      for (int c = max(col - R, 0); c <= min(col + R, n - 1); ++c) {
        int z = ext[r * n + c].x;  // INT_MAX for an empty cell
        if (z != 0x7fffffff && uint(z) - uint(ground) <= pc.band_z) add_signed(gsum, z), ++gcnt;
      }
    f11 = above_local_ground(h, gsum, gcnt);
    // 12: the lowest pair sum over the half window (each opposite pair once), exact integers.
    Sum64 best = pair_sum(e.x, e.x);
    for (int dr = 0; dr <= R; ++dr)
      for (int dc = -R; dc <= R; ++dc) {
        if (dr == 0 && dc <= 0) continue;
        int r1 = row + dr, c1 = col + dc, r2 = row - dr, c2 = col - dc;
        if (r1 >= n || r2 < 0 || c1 < 0 || c1 >= n || c2 < 0 || c2 >= n) continue;
        int a = ext[r1 * n + c1].x, b = ext[r2 * n + c2].x;
        if (a == 0x7fffffff || b == 0x7fffffff) continue;
        Sum64 s = pair_sum(a, b);
        if (less64(s, best)) best = s;
      }
    f12 = above_local_ground(h, best, 2);
    precise float ratio = features[uint(cell) * F] * count_scale[cell];
    f13 = ratio;
  }
  uint base = uint(cell) * F;
  features[base + 5] = f5;
  features[base + 6] = f6;
  features[base + 7] = f7;
  features[base + 9] = f9;
  features[base + 10] = f10;
  features[base + 11] = f11;
  features[base + 12] = f12;
  features[base + 13] = f13;
}
