#version 450
// Cell features 0..4 (count, mean_height, height_std, height_range, height_disturbance) of
// every cell (2-D dispatch, x = column, y = row; an empty cell gets zeros) from its binned
// points, 4 packed points per 32-byte load: exact integer sums (CellMoments in
// host/grid/cell_features.h), then the same double operations as features_from_moments in
// host/grid/cell_features.cpp. Also, for the neighbourhood passes, ext[cell] = (min Z, max Z,
// mean height bits, 0), (INT_MAX, INT_MIN, +inf, 0) for an empty cell.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#include "common.glsl"

const uint F = 8;  // kCellFeatureCount
layout(std430, binding = 0) readonly buffer Sorted { u64vec4 pts4[]; };
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  float cell_m;
  float ridge;
} pc;

// hi * 2^32 + lo of a sum kept as (sum of high halves, sum of low halves), carry moved up.
double pair_value(int64_t hi, uint64_t lo) {
  int64_t h = hi + int64_t(lo >> 32);
  return double(h) * 4294967296.0LF + double(lo & 0xffffffffUL);
}

void main() {
  uint col = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y;
  uint n_side = pc.cells_per_side;
  if (col >= n_side || row >= n_side) return;
  uint cell = row * n_side + col;
  uvec2 o = offs[cell];
  uint n = o.y, first = o.x >> 2;
  uint64_t su = 0, sv = 0, suu = 0, svv = 0, suv = 0, szzlo = 0, suzlo = 0, svzlo = 0;
  int64_t sz = 0, szzhi = 0, suzhi = 0, svzhi = 0;
  int zmin = 0x7fffffff, zmax = -0x7fffffff - 1;
  for (uint j = 0u; j < n; j += 4u) {
    u64vec4 w = pts4[first + (j >> 2)];
    for (uint k = 0u; k < 4u; ++k) {
      if (j + k < n) {
        uint uv = uint(w[k] >> 32);
        uint U = uv & 0xffffu, V = uv >> 16;
        int Zi = int(uint(w[k] & 0xffffffffUL));
        su += U;
        sv += V;
        sz += Zi;
        suu += U * U;  // < 2^32: 32-bit products
        svv += V * V;
        suv += U * V;
        // 32 x 32 -> 64-bit products as (high, low) words: exactly the pairs the sums keep.
        int hi;
        uint lo;
        imulExtended(int(U), Zi, hi, lo);
        suzhi += hi;
        suzlo += lo;
        imulExtended(int(V), Zi, hi, lo);
        svzhi += hi;
        svzlo += lo;
        imulExtended(Zi, Zi, hi, lo);
        szzhi += hi;
        szzlo += lo;
        zmin = min(zmin, Zi);
        zmax = max(zmax, Zi);
      }
    }
  }
  float f0 = 0.0, f1 = 0.0, f2 = 0.0, f3 = 0.0, f4 = 0.0;
  float mean_out = uintBitsToFloat(0x7f800000u);
  if (n != 0u) {
    precise double dn = double(n), inv_n = 1.0LF / dn;
    precise double dsu = double(su), dsv = double(sv), dsz = double(sz);
    precise double Suu = double(suu) - dsu * dsu * inv_n;
    precise double Svv = double(svv) - dsv * dsv * inv_n;
    precise double Suv = double(suv) - dsu * dsv * inv_n;
    precise double Suz = pair_value(suzhi, suzlo) - dsu * dsz * inv_n;
    precise double Svz = pair_value(svzhi, svzlo) - dsv * dsz * inv_n;
    precise double Szz = pair_value(szzhi, szzlo) - dsz * dsz * inv_n;
    precise double hx = double(pc.cell_m) / 65536.0LF, hz = 1.0LF / 1048576.0LF;
    precise double sxx = Suu * hx * hx, syy = Svv * hx * hx, sxy = Suv * hx * hx;
    precise double sxz = Suz * hx * hz, syz = Svz * hx * hz, szz = max(Szz, 0.0LF) * hz * hz;
    precise double lambda = dn * double(pc.ridge);
    precise double A = sxx + lambda, C = syy + lambda;
    precise double inv_det = 1.0LF / (A * C - sxy * sxy);
    precise double sa = (C * sxz - sxy * syz) * inv_det, sb = (A * syz - sxy * sxz) * inv_det;
    precise double fit = sa * (sa * sxx + sb * sxy) + sb * (sa * sxy + sb * syy);
    precise double ssr = max(0.0LF, szz - 2.0LF * (sa * sxz + sb * syz) + fit);
    precise double range = (double(zmax) - double(zmin)) * hz;
    float mean = float(dsz * inv_n * hz);
    f0 = float(n);
    f1 = mean;
    f2 = float(sqrt(szz * inv_n));
    f3 = float(range);
    f4 = float(sqrt(ssr * inv_n));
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
