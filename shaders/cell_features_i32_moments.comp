#version 450
// The int32-pair path (MomentPath::Int32Pairs), step 1 of the cell features: per cell (2-D
// dispatch, x = column, y = row; every cell) the exact integer sums of CellMoments
// (host/grid/cell_features.h) as 32-bit word pairs with carries (uvec2(lo, hi), two's
// complement where signed; the UZ, VZ, ZZ products as imulExtended's (high, low) words summed
// apart, exactly as the 64-bit pass does), from 2 points per 16-byte load (Z, U | V << 16).
// It writes what needs no double arithmetic: count and height_range (an exact integer times
// 2^-20 rounded once to float: the CPU's (double(max Z) - double(min Z)) * 2^-20 is exact in
// double, so its float is the same correctly rounded value), zeros for features 1, 2, 4..7, and
// ext[cell] = (min Z, max Z, +inf, 0). An occupied cell is appended to the work list (an atomic
// counter; the lane whose index is a multiple of 64 adds one workgroup to the indirect dispatch
// counts) with its sums; cell_features_i32 (or _program) then computes features 1, 2, 4 and the
// mean of the listed cells only, in soft double, and cell_features_step_i32 features 5..7.
// Empty cells (most of a 200 x 200 grid) cost no soft-double operation.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint F = 8;  // kCellFeatureCount
layout(std430, binding = 0) readonly buffer Sorted { uvec4 pts2[]; };
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
// work = (workgroups of 64 listed cells, 1, 1, listed cells): reset by cell_features_bin_scan_i32
layout(std430, binding = 4) buffer Work { uint work[4]; };
// Per listed cell, 6 uvec4 (kMomentWords in cell_features.cpp):
//   (cell, n, su.lo, su.hi), (sv, sz), (suu, svv), (suv, suz hi), (svz hi, szz hi),
//   (suz lo, svz lo, szz lo, 0)
// where "hi" of a product sum is floor(T / 2^32) (the high-word sum with the low words' carry)
// and "lo" is T mod 2^32.
layout(std430, binding = 5) writeonly buffer Moments { uvec4 mom[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  float cell_m;
  float ridge;
} pc;

// a += b (64-bit words)
void acc(inout uvec2 a, uint b) {
  uint c;
  a.x = uaddCarry(a.x, b, c);
  a.y += c;
}
// a += b sign-extended (a two's complement 64-bit integer)
void acc_signed(inout uvec2 a, int b) {
  uint c;
  a.x = uaddCarry(a.x, uint(b), c);
  a.y += c + (b < 0 ? 0xffffffffu : 0u);
}
// hi + the carry word of lo (the pair's floor(T / 2^32))
uvec2 carry_up(uvec2 hi, uvec2 lo) {
  uint c;
  uint x = uaddCarry(hi.x, lo.y, c);
  return uvec2(x, hi.y + c);
}

void main() {
  uint col = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y;
  uint n_side = pc.cells_per_side;
  if (col >= n_side || row >= n_side) return;
  uint cell = row * n_side + col;
  uvec2 o = offs[cell];
  uint n = o.y, first = o.x >> 1;
  uvec2 su = uvec2(0u), sv = uvec2(0u), sz = uvec2(0u), suu = uvec2(0u), svv = uvec2(0u),
        suv = uvec2(0u);
  uvec2 suzhi = uvec2(0u), suzlo = uvec2(0u), svzhi = uvec2(0u), svzlo = uvec2(0u),
        szzhi = uvec2(0u), szzlo = uvec2(0u);
  int zmin = 0x7fffffff, zmax = -0x7fffffff - 1;
  for (uint j = 0u; j < n; j += 2u) {
    uvec4 w = pts2[first + (j >> 1)];
    for (uint k = 0u; k < 2u; ++k) {
      if (j + k < n) {
        uint uv = k == 0u ? w.y : w.w;
        int Zi = int(k == 0u ? w.x : w.z);
        uint U = uv & 0xffffu, V = uv >> 16;
        acc(su, U);
        acc(sv, V);
        acc_signed(sz, Zi);
        acc(suu, U * U);  // < 2^32: 32-bit products
        acc(svv, V * V);
        acc(suv, U * V);
        int hi;
        uint lo;
        imulExtended(int(U), Zi, hi, lo);
        acc_signed(suzhi, hi);
        acc(suzlo, lo);
        imulExtended(int(V), Zi, hi, lo);
        acc_signed(svzhi, hi);
        acc(svzlo, lo);
        imulExtended(Zi, Zi, hi, lo);
        acc_signed(szzhi, hi);
        acc(szzlo, lo);
        zmin = min(zmin, Zi);
        zmax = max(zmax, Zi);
      }
    }
  }
  // max Z - min Z < 2^32 as an unsigned word, converted once (correctly rounded) and scaled by
  // 2^-20 exactly (no float result of it is subnormal).
  float range = n != 0u ? float(uint(zmax) - uint(zmin)) * (1.0 / 1048576.0) : 0.0;
  uint base = cell * F;
  features[base + 0] = float(n);
  features[base + 1] = 0.0;
  features[base + 2] = 0.0;
  features[base + 3] = range;
  features[base + 4] = 0.0;
  features[base + 5] = 0.0;
  features[base + 6] = 0.0;
  features[base + 7] = 0.0;
  ext[cell] = ivec4(zmin, zmax, floatBitsToInt(uintBitsToFloat(0x7f800000u)), 0);
  if (n != 0u) {
    uint idx = atomicAdd(work[3], 1u);
    if ((idx & 63u) == 0u) atomicAdd(work[0], 1u);
    uvec2 suz = carry_up(suzhi, suzlo), svz = carry_up(svzhi, svzlo), szz = carry_up(szzhi, szzlo);
    uint m = idx * 6u;
    mom[m] = uvec4(cell, n, su);
    mom[m + 1u] = uvec4(sv, sz);
    mom[m + 2u] = uvec4(suu, svv);
    mom[m + 3u] = uvec4(suv, suz);
    mom[m + 4u] = uvec4(svz, szz);
    mom[m + 5u] = uvec4(suzlo.x, svzlo.x, szzlo.x, 0u);
  }
}
