// SPDX-License-Identifier: Apache-2.0
#version 450
// Cell features 0..4 (count, mean_height, height_std, height_range, height_disturbance) of
// every cell (2-D dispatch, x = column, y = row; an empty cell gets zeros) from its binned
// points, 4 packed points per 32-byte load: exact integer sums (CellMoments in
// host/grid/cell_features.h), then the same double operations as features_from_moments in
// host/grid/cell_features.cpp, and remission_mean from the quantised remission of each slot
// (cell_features_bin_scatter writes it beside the point). Points more than the height cap above
// the cell's lowest point are left out (GridSpec::height_cap_m). Also, for the neighbourhood
// passes, ext[cell] = (min Z, max Z, mean height bits, sum of R), (INT_MAX, INT_MIN, +inf, 0)
// for an empty cell.
//
// cell_features_i32, the int32-pair path's variant (MomentPath::Int32Pairs: no shaderInt64 or
// shaderFloat64), runs over the occupied cells that cell_features_bin_scan_i32 listed (1-D
// indirect dispatch; cell_features_i32_clear wrote the empty cells), 2 points per 16-byte load,
// keeps the sums as 32-bit word pairs with carries and does the same double operations in
// soft_f64.glsl's correctly rounded binary64, so that every feature has the CPU's bits (GPUs
// and CPU devices alike). Every operand and result there is zero or a normal double, so it
// takes the lean sf_mul_n / sf_add_n / sf_sub_n: the sums are integers below 2^87 (at least 1
// when nonzero), 1 / n >= 2^-24, hx >= 0.1 m / 65536 > 2^-20, so every nonzero product, sum and
// difference lies between 2^-300 and 2^300 (a difference of two doubles is a multiple of the
// smaller one's ulp); lambda = n * 0.0025 > 0 keeps det >= lambda^2 > 0. Written branch-free
// where it matters: lavapipe runs every branch under a lane mask, and its build time grows with
// the branchy code (the generic sf_* straight-line form took 16-20 s to build, this one about
// 0.2 s: perf/results/gpu-ready.md).
//
// The feature formulas (moment_features() below) are written once, on the type D and the operations
// d_* that each path defines: double with `precise` (no contraction), or soft double.
// vkt-shader-variant cell_features_i32 -DVKT_INT32_PAIRS
#extension GL_GOOGLE_include_directive : require
#ifndef VKT_INT32_PAIRS
#extension GL_EXT_shader_explicit_arithmetic_types_int64 : require
#endif
#include "common.glsl"
#include "cell_feature_count.glsl"

#ifdef VKT_INT32_PAIRS
#include "soft_f64.glsl"

layout(std430, binding = 0) readonly buffer Sorted { uvec4 pts[]; };  // 2 points per load: (Z, U | V << 16)
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
layout(std430, binding = 4) readonly buffer Work { uint work[4]; };  // work[3]: listed cells
layout(std430, binding = 5) readonly buffer List { uint list[]; };   // the occupied cells
// Per n < pc.table_n: the CPU's 1.0 / double(n) and double(n) * double(ridge) (host-computed, so
// its bits; larger n divide and multiply in soft double).
layout(std430, binding = 6) readonly buffer NTable { uvec4 ntab[]; };
layout(std430, binding = 7) readonly buffer Rem { uint rem[]; };  // per slot: quantised remission
layout(push_constant) uniform Push {
  uint table_n;
  uint pad;
  uvec2 hx;     // double(cell_m) / 65536 (exact)
  uvec2 ridge;  // double(ridge)
  uint cap;        // GridSpec::height_cap_z(), saturated to 2^32 - 1 (no cap)
  uint remission;  // 1: the scan has remission (has_remission); 0: remission_mean is NaN
} pc;

// ---- the int32-pair path: sums as (low, high) words, soft double ----
#define D uvec2
#define U64 uvec2
#define I64 uvec2
#define Load uvec4
const uint kPointsPerLoad = 2u;
uint point_uv(Load w, uint k) { return k == 0u ? w.y : w.w; }
int point_z(Load w, uint k) { return int(k == 0u ? w.x : w.z); }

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
// x * 2^k for a double x that is zero or normal with a normal result: exact, the exponent moved.
uvec2 times_pow2(uvec2 x, int k) { return sf_is_zero(x) ? x : uvec2(x.x, x.y + uint(k << 20)); }
// The CPU's pair_value of a product sum T kept as (high words, low words): h * 2^32 + lo,
// h = hi + the carry word of lo = floor(T / 2^32), lo = T mod 2^32.
uvec2 pair_value(uvec2 hi, uvec2 lo) {
  uint c;
  uvec2 h = uvec2(uaddCarry(hi.x, lo.y, c), 0u);
  h.y = hi.y + c;
  return sf_add_n(times_pow2(sf_from_i64_n(h), 32), sf_from_u64_n(uvec2(lo.x, 0u)));
}

const uvec2 kOne = uvec2(0u, 0x3ff00000u);
D d_zero() { return uvec2(0u); }
D d_u32(uint x) { return sf_from_u64_n(uvec2(x, 0u)); }
D d_u64(U64 x) { return sf_from_u64_n(x); }
D d_i64(I64 x) { return sf_from_i64_n(x); }
D d_add(D a, D b) { return sf_add_n(a, b); }
D d_sub(D a, D b) { return sf_sub_n(a, b); }
D d_mul(D a, D b) { return sf_mul_n(a, b); }
D d_recip(D a) { return sf_div(kOne, a); }
D d_max(D a, D b) { return sf_max(a, b); }
D d_from_f32(float a) { return sf_from_f32(a); }
float d_to_f32(D a) { return sf_to_f32_n(a); }
float d_sqrt_to_f32(D a) { return sf_sqrt_to_f32(a); }
// Multiplications by powers of two are exact (every value here is zero or normal, and so are
// the products): 2^-20 (hz) and 2 always; hx = cell_m / 65536 when cell_m is a power of two (the
// default 0.5 m; specialization constants from CellFeaturePass).
layout(constant_id = 4) const bool HX_POW2 = false;
layout(constant_id = 5) const int HX_LOG2 = 0;
D d_times_hz(D x) { return times_pow2(x, -20); }
D d_times_hx(D x) { return HX_POW2 ? times_pow2(x, HX_LOG2) : sf_mul_n(x, pc.hx); }
D d_times_2(D x) { return times_pow2(x, 1); }
// 1 / n and n * ridge: tabled for small n (n >= 1 here).
void n_terms(uint n, D dn, out D inv_n, out D lambda) {
  if (n < pc.table_n) {
    uvec4 t = ntab[n];
    inv_n = t.xy;
    lambda = t.zw;
  } else {
    inv_n = sf_div(kOne, dn);
    lambda = sf_mul_n(dn, pc.ridge);
  }
}
// height_range: max Z - min Z < 2^32 as an unsigned word, converted once (correctly rounded)
// and scaled by 2^-20 exactly; the CPU's (double(max Z) - double(min Z)) * 2^-20 is exact in
// double, so its float is the same correctly rounded value.
float height_range(int zmin, int zmax) { return float(uint(zmax) - uint(zmin)) * (1.0 / 1048576.0); }
// This invocation's cell: the i-th listed one (false past the list).
bool this_cell(out uint cell) {
  uint i = gl_GlobalInvocationID.x;
  if (i >= work[3]) return false;
  cell = list[i];
  return true;
}

#else
layout(std430, binding = 0) readonly buffer Sorted { u64vec4 pts[]; };
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
layout(std430, binding = 4) readonly buffer Rem { uint rem[]; };  // per slot: quantised remission
layout(push_constant) uniform Push {
  uint cells_per_side;
  int ground_r;
  float cell_m;
  float ridge;
  uint cap;        // GridSpec::height_cap_z(), saturated to 2^32 - 1 (no cap)
  uint remission;  // 1: the scan has remission (has_remission); 0: remission_mean is NaN
  uint pad0, pad1;
} pc;

// ---- the int64 path: 64-bit sums, double ----
#define D double
#define U64 uint64_t
#define I64 int64_t
#define Load u64vec4
const uint kPointsPerLoad = 4u;
uint point_uv(Load w, uint k) { return uint(w[k] >> 32); }
int point_z(Load w, uint k) { return int(uint(w[k] & 0xffffffffUL)); }

void acc(inout uint64_t a, uint b) { a += b; }
void acc_signed(inout int64_t a, int b) { a += b; }
// hi * 2^32 + lo of a sum kept as (sum of high halves, sum of low halves), carry moved up.
double pair_value(int64_t hi, uint64_t lo) {
  int64_t h = hi + int64_t(lo >> 32);
  return double(h) * 4294967296.0LF + double(lo & 0xffffffffUL);
}

D d_zero() { return 0.0LF; }
D d_u32(uint x) { return double(x); }
D d_u64(U64 x) { return double(x); }
D d_i64(I64 x) { return double(x); }
D d_add(D a, D b) {
  precise D r = a + b;
  return r;
}
D d_sub(D a, D b) {
  precise D r = a - b;
  return r;
}
D d_mul(D a, D b) {
  precise D r = a * b;
  return r;
}
D d_recip(D a) {
  precise D r = 1.0LF / a;
  return r;
}
D d_max(D a, D b) { return max(a, b); }
D d_from_f32(float a) { return double(a); }
float d_to_f32(D a) { return float(a); }
float d_sqrt_to_f32(D a) { return float(sqrt(a)); }
D d_times_hz(D x) { return d_mul(x, 1.0LF / 1048576.0LF); }
D d_times_hx(D x) { return d_mul(x, double(pc.cell_m) / 65536.0LF); }
D d_times_2(D x) { return d_mul(2.0LF, x); }
void n_terms(uint n, D dn, out D inv_n, out D lambda) {
  inv_n = d_recip(dn);
  lambda = d_mul(dn, double(pc.ridge));
}
float height_range(int zmin, int zmax) {
  precise double range = (double(zmax) - double(zmin)) * (1.0LF / 1048576.0LF);
  return float(range);
}
// This invocation's cell: 2-D over the grid, x = column, y = row (false outside it).
bool this_cell(out uint cell) {
  uint col = gl_GlobalInvocationID.x, row = gl_GlobalInvocationID.y;
  uint n_side = pc.cells_per_side;
  cell = row * n_side + col;
  return col < n_side && row < n_side;
}
#endif

// The exact sums of CellMoments (the UZ, VZ, ZZ products as imulExtended's (high, low) words
// summed apart: exactly the pairs pair_value takes).
struct Sums {
  U64 su, sv, suu, svv, suv, suzlo, svzlo, szzlo;
  I64 sz, suzhi, svzhi, szzhi;
  int zmin, zmax;
  uint n;   // the points kept (all but those above the height cap)
  uint sr;  // their quantised remission, summed (< 2^32: at most 255 x (2^24 - 1))
};

void add_point(inout Sums s, uint uv, int Zi) {
  uint U = uv & 0xffffu, V = uv >> 16;
  acc(s.su, U);
  acc(s.sv, V);
  acc_signed(s.sz, Zi);
  acc(s.suu, U * U);  // < 2^32: 32-bit products
  acc(s.svv, V * V);
  acc(s.suv, U * V);
  int hi;
  uint lo;
  imulExtended(int(U), Zi, hi, lo);
  acc_signed(s.suzhi, hi);
  acc(s.suzlo, lo);
  imulExtended(int(V), Zi, hi, lo);
  acc_signed(s.svzhi, hi);
  acc(s.svzlo, lo);
  imulExtended(Zi, Zi, hi, lo);
  acc_signed(s.szzhi, hi);
  acc(s.szzlo, lo);
  s.zmin = min(s.zmin, Zi);
  s.zmax = max(s.zmax, Zi);
}

// The lowest Z of the n points of a cell from slot `first` on (the height cap's reference).
int lowest_z(uint first, uint n) {
  int lowest = 0x7fffffff;
  uint base = first / kPointsPerLoad;
  for (uint j = 0u; j < n; j += kPointsPerLoad) {
    Load w = pts[base + j / kPointsPerLoad];
    for (uint k = 0u; k < kPointsPerLoad; ++k)
      if (j + k < n) lowest = min(lowest, point_z(w, k));
  }
  return lowest;
}

// The n points of a cell from slot `first` on (a multiple of 4), but those more than the height
// cap above the cell's lowest point (as the CPU's cell_moments: a second read of the points;
// the difference is exact as a 32-bit word, since it lies in [0, 2^32)).
Sums cell_sums(uint first, uint n) {
  Sums s;
  s.su = s.sv = s.suu = s.svv = s.suv = s.suzlo = s.svzlo = s.szzlo = U64(0);
  s.sz = s.suzhi = s.svzhi = s.szzhi = I64(0);
  s.zmin = 0x7fffffff;
  s.zmax = -0x7fffffff - 1;
  s.n = 0u;
  s.sr = 0u;
  const bool capped = pc.cap != 0xffffffffu;
  int lowest = capped ? lowest_z(first, n) : 0;
  uint base = first / kPointsPerLoad;
  for (uint j = 0u; j < n; j += kPointsPerLoad) {
    Load w = pts[base + j / kPointsPerLoad];
    for (uint k = 0u; k < kPointsPerLoad; ++k) {
      int z = point_z(w, k);
      if (j + k < n && (!capped || uint(z) - uint(lowest) <= pc.cap)) {
        add_point(s, point_uv(w, k), z);
        s.n += 1u;
        if (pc.remission != 0u) s.sr += rem[first + j + k];
      }
    }
  }
  return s;
}

// The features this pass writes, in the order of moment_features' f[]: their rows in
// host/grid/cell_feature_table.h (count, mean_height, height_std, height_range,
// height_disturbance, remission_mean).
const uint kMomentFeatures = 6u;
const uint kMomentFeature[kMomentFeatures] = uint[](0u, 1u, 2u, 3u, 4u, 8u);

// The features of an occupied cell (n >= 1): features_from_moments' double operations in its
// order (the CPU reference is built with -ffp-contract=off), each correctly rounded, so each
// result has the CPU's bits.
void moment_features(Sums s, uint n, out float f[kMomentFeatures]) {
  D dn = d_u32(n), inv_n, lambda;
  n_terms(n, dn, inv_n, lambda);
  D dsu = d_u64(s.su), dsv = d_u64(s.sv), dsz = d_i64(s.sz);
  D Suu = d_sub(d_u64(s.suu), d_mul(d_mul(dsu, dsu), inv_n));
  D Svv = d_sub(d_u64(s.svv), d_mul(d_mul(dsv, dsv), inv_n));
  D Suv = d_sub(d_u64(s.suv), d_mul(d_mul(dsu, dsv), inv_n));
  D Suz = d_sub(pair_value(s.suzhi, s.suzlo), d_mul(d_mul(dsu, dsz), inv_n));
  D Svz = d_sub(pair_value(s.svzhi, s.svzlo), d_mul(d_mul(dsv, dsz), inv_n));
  D Szz = d_sub(pair_value(s.szzhi, s.szzlo), d_mul(d_mul(dsz, dsz), inv_n));
  D sxx = d_times_hx(d_times_hx(Suu)), syy = d_times_hx(d_times_hx(Svv)),
    sxy = d_times_hx(d_times_hx(Suv));
  D sxz = d_times_hz(d_times_hx(Suz)), syz = d_times_hz(d_times_hx(Svz)),
    szz = d_times_hz(d_times_hz(d_max(Szz, d_zero())));
  D A = d_add(sxx, lambda), C = d_add(syy, lambda);
  D inv_det = d_recip(d_sub(d_mul(A, C), d_mul(sxy, sxy)));
  D a = d_mul(d_sub(d_mul(C, sxz), d_mul(sxy, syz)), inv_det);
  D b = d_mul(d_sub(d_mul(A, syz), d_mul(sxy, sxz)), inv_det);
  D fit = d_add(d_mul(a, d_add(d_mul(a, sxx), d_mul(b, sxy))),
                d_mul(b, d_add(d_mul(a, sxy), d_mul(b, syy))));
  D ssr = d_max(d_zero(), d_add(d_sub(szz, d_times_2(d_add(d_mul(a, sxz), d_mul(b, syz)))), fit));
  f[0] = float(n);
  f[1] = d_to_f32(d_times_hz(d_mul(dsz, inv_n)));  // |mean| in [2^-44, 2^11] or 0
  f[2] = d_sqrt_to_f32(d_mul(szz, inv_n));
  f[3] = height_range(s.zmin, s.zmax);
  f[4] = d_sqrt_to_f32(d_mul(ssr, inv_n));
  // remission_mean: the CPU's double(sum R) * (1 / n) * (1 / 255), NaN without remission.
  f[5] = pc.remission != 0u ? d_to_f32(d_mul(d_mul(d_u32(s.sr), inv_n), d_recip(d_u32(255u))))
                            : uintBitsToFloat(0x7fc00000u);
}

void main() {
  uint cell;
  if (!this_cell(cell)) return;
  uvec2 o = offs[cell];
  Sums s = cell_sums(o.x, o.y);
  float f[kMomentFeatures];
  for (uint k = 0u; k < kMomentFeatures; ++k) f[k] = 0.0;  // an empty cell's
  float mean = uintBitsToFloat(0x7f800000u);                // +inf marks an empty cell in ext
  if (s.n != 0u) {  // always, for a listed cell (the lowest point is always kept)
    moment_features(s, s.n, f);
    mean = f[1];
  }
  uint base = cell * F;
  for (uint k = 0u; k < kMomentFeatures; ++k) features[base + kMomentFeature[k]] = f[k];
  ext[cell] = ivec4(s.zmin, s.zmax, floatBitsToInt(mean), int(s.sr));
}
