#version 450
// cell_features for devices without shaderInt64 and shaderFloat64: the same exact integer
// moments, kept as 32-bit word pairs with carries (uvec2(lo, hi), two's complement where
// signed), and the same double operations as features_from_moments in
// host/grid/cell_features.cpp done in soft_f64.glsl's correctly rounded binary64, so that
// every feature has the CPU's bits. Points come 2 per 16-byte load as (Z, U | V << 16).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "soft_f64.glsl"

const uint F = 8;  // kCellFeatureCount
layout(std430, binding = 0) readonly buffer Sorted { uvec4 pts2[]; };
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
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
// hi * 2^32 + lo of a sum kept as (sum of high halves, sum of low halves), carry moved up:
// the shader's and the CPU's pair_value.
uvec2 pair_value(uvec2 hi, uvec2 lo) {
  uvec2 h = u64_add(hi, uvec2(lo.y, 0u));
  return sf_add(sf_mul(sf_from_i64(h), uvec2(0u, 0x41f00000u)), sf_from_u32(lo.x));  // 2^32
}
// x * y * z, left to right
uvec2 mul3(uvec2 x, uvec2 y, uvec2 z) { return sf_mul(sf_mul(x, y), z); }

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
  float f0 = 0.0, f1 = 0.0, f2 = 0.0, f3 = 0.0, f4 = 0.0;
  float mean_out = uintBitsToFloat(0x7f800000u);
  if (n != 0u) {
    const uvec2 one = uvec2(0u, 0x3ff00000u), two = uvec2(0u, 0x40000000u), zero = uvec2(0u);
    const uvec2 hz = uvec2(0u, 0x3eb00000u);  // 2^-20
    uvec2 dn = sf_from_u32(n), inv_n = sf_div(one, dn);
    uvec2 dsu = sf_from_u64(su), dsv = sf_from_u64(sv), dsz = sf_from_i64(sz);
    uvec2 Suu = sf_sub(sf_from_u64(suu), mul3(dsu, dsu, inv_n));
    uvec2 Svv = sf_sub(sf_from_u64(svv), mul3(dsv, dsv, inv_n));
    uvec2 Suv = sf_sub(sf_from_u64(suv), mul3(dsu, dsv, inv_n));
    uvec2 Suz = sf_sub(pair_value(suzhi, suzlo), mul3(dsu, dsz, inv_n));
    uvec2 Svz = sf_sub(pair_value(svzhi, svzlo), mul3(dsv, dsz, inv_n));
    uvec2 Szz = sf_sub(pair_value(szzhi, szzlo), mul3(dsz, dsz, inv_n));
    uvec2 hx = sf_div(sf_from_f32(pc.cell_m), uvec2(0u, 0x40f00000u));  // / 65536
    uvec2 sxx = mul3(Suu, hx, hx), syy = mul3(Svv, hx, hx), sxy = mul3(Suv, hx, hx);
    uvec2 sxz = mul3(Suz, hx, hz), syz = mul3(Svz, hx, hz), szz = mul3(sf_max(Szz, zero), hz, hz);
    uvec2 lambda = sf_mul(dn, sf_from_f32(pc.ridge));
    uvec2 A = sf_add(sxx, lambda), C = sf_add(syy, lambda);
    uvec2 inv_det = sf_div(one, sf_sub(sf_mul(A, C), sf_mul(sxy, sxy)));
    uvec2 a = sf_mul(sf_sub(sf_mul(C, sxz), sf_mul(sxy, syz)), inv_det);
    uvec2 b = sf_mul(sf_sub(sf_mul(A, syz), sf_mul(sxy, sxz)), inv_det);
    uvec2 fit = sf_add(sf_mul(a, sf_add(sf_mul(a, sxx), sf_mul(b, sxy))),
                       sf_mul(b, sf_add(sf_mul(a, sxy), sf_mul(b, syy))));
    uvec2 ssr = sf_max(
        zero, sf_add(sf_sub(szz, sf_mul(two, sf_add(sf_mul(a, sxz), sf_mul(b, syz)))), fit));
    float mean = sf_to_f32(mul3(dsz, inv_n, hz));
    f0 = float(n);
    f1 = mean;
    f2 = sf_to_f32(sf_sqrt(sf_mul(szz, inv_n)));
    f3 = sf_to_f32(sf_mul(sf_sub(sf_from_i32(zmax), sf_from_i32(zmin)), hz));
    f4 = sf_to_f32(sf_sqrt(sf_mul(ssr, inv_n)));
    mean_out = mean;
  }
  uint base = cell * F;
  features[base + 0] = f0;
  features[base + 1] = f1;
  features[base + 2] = f2;
  features[base + 3] = f3;
  features[base + 4] = f4;
  ext[cell] = ivec4(zmin, zmax, floatBitsToInt(mean_out), 0);
}
