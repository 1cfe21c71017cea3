// The body of cell_features_i32.comp: features 1, 2, 4 and the mean of ext of the listed
// (occupied) cells in soft double, straight-line, with the lean sf_mul_n / sf_add_n / sf_sub_n
// of soft_f64.glsl. Every operand and result here is zero or a normal double: the sums are
// integers below 2^87 (at least 1 when nonzero), 1 / n >= 2^-24, hx >= 0.1 m / 65536 > 2^-20,
// so every nonzero product, sum and difference lies between 2^-300 and 2^300 (a difference of
// two doubles is a multiple of the smaller one's ulp); lambda = n * 0.0025 > 0 keeps
// det >= lambda^2 > 0. Written branch-free where it matters: lavapipe runs every branch under a
// lane mask, and its build time grows with the branchy code (the generic sf_* straight-line
// form took 16-20 s to build, this one about 0.2 s: perf/results/gpu-ready.md).
#ifndef VKT_CELL_FEATURES_I32_GLSL
#define VKT_CELL_FEATURES_I32_GLSL
const uint F = 8;  // kCellFeatureCount
layout(std430, binding = 0) readonly buffer Sorted { uvec4 pts2[]; };  // 2 points per load: (Z, U | V << 16)
layout(std430, binding = 1) readonly buffer Offsets { uvec2 offs[]; };
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { ivec4 ext[]; };
layout(std430, binding = 4) readonly buffer Work { uint work[4]; };  // work[3]: listed cells
layout(std430, binding = 5) readonly buffer List { uint list[]; };   // the occupied cells
// Per n < pc.table_n: the CPU's 1.0 / double(n) and double(n) * double(ridge) (host-computed, so
// its bits; larger n divide and multiply in soft double).
layout(std430, binding = 6) readonly buffer NTable { uvec4 ntab[]; };
layout(push_constant) uniform Push {
  uint table_n;
  uint pad;
  uvec2 hx;     // double(cell_m) / 65536 (exact)
  uvec2 ridge;  // double(ridge)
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
// hi + the carry word of lo: floor(T / 2^32) of a product sum T kept as (high words, low words)
uvec2 carry_up(uvec2 hi, uvec2 lo) {
  uint c;
  uint x = uaddCarry(hi.x, lo.y, c);
  return uvec2(x, hi.y + c);
}

// x * 2^32 for a double x that is an integer of at most 64 bits: exact, the exponent moved up
// (zero stays zero).
uvec2 times_2_32(uvec2 x) { return sf_is_zero(x) ? x : uvec2(x.x, x.y + (32u << 20)); }
// x * 2^k for a double x that is zero or normal with a normal result: exact, the exponent moved.
uvec2 times_pow2(uvec2 x, int k) { return sf_is_zero(x) ? x : uvec2(x.x, x.y + uint(k << 20)); }

// h * 2^32 + lo, h = floor(T / 2^32) (carry already moved up), lo = T mod 2^32: the CPU's
// pair_value.
uvec2 pair_value(uvec2 h, uint lo) {
  return sf_add_n(times_2_32(sf_from_i64_n(h)), sf_from_u64_n(uvec2(lo, 0u)));
}
// x * y * z, left to right
uvec2 mul3(uvec2 x, uvec2 y, uvec2 z) { return sf_mul_n(sf_mul_n(x, y), z); }

// Multiplications by powers of two are exact (every value here is zero or normal, and so are
// the products): 2^-20 (hz) and 2 always; hx = cell_m / 65536 when cell_m is a power of two (the
// default 0.5 m; specialization constants from CellFeaturePass).
layout(constant_id = 3) const bool HX_POW2 = false;
layout(constant_id = 4) const int HX_LOG2 = 0;
uvec2 times_hz(uvec2 x) { return times_pow2(x, -20); }
uvec2 times_hx(uvec2 x) { return HX_POW2 ? times_pow2(x, HX_LOG2) : sf_mul_n(x, pc.hx); }

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= work[3]) return;
  uint cell = list[i];
  uvec2 o = offs[cell];
  uint n = o.y, first = o.x >> 1;  // n >= 1
  // The exact sums of CellMoments as 32-bit word pairs with carries (two's complement where
  // signed; the UZ, VZ, ZZ products as imulExtended's (high, low) words summed apart, exactly
  // as the 64-bit pass does).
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
  uvec2 suzh = carry_up(suzhi, suzlo), svzh = carry_up(svzhi, svzlo),
        szzh = carry_up(szzhi, szzlo);
  const uvec2 one = uvec2(0u, 0x3ff00000u);
  uvec2 dn = sf_from_u64_n(uvec2(n, 0u)), inv_n, lambda;
  if (n < pc.table_n) {
    uvec4 t = ntab[n];
    inv_n = t.xy;
    lambda = t.zw;
  } else {
    inv_n = sf_div(one, dn);
    lambda = sf_mul_n(dn, pc.ridge);
  }
  // features_from_moments' double operations in its order (the CPU reference is built with
  // -ffp-contract=off), each correctly rounded, so each result has the CPU's bits.
  const uvec2 zero = uvec2(0u);
  uvec2 dsu = sf_from_u64_n(su), dsv = sf_from_u64_n(sv), dsz = sf_from_i64_n(sz);
  uvec2 Suu = sf_sub_n(sf_from_u64_n(suu), mul3(dsu, dsu, inv_n));
  uvec2 Svv = sf_sub_n(sf_from_u64_n(svv), mul3(dsv, dsv, inv_n));
  uvec2 Suv = sf_sub_n(sf_from_u64_n(suv), mul3(dsu, dsv, inv_n));
  uvec2 Suz = sf_sub_n(pair_value(suzh, suzlo.x), mul3(dsu, dsz, inv_n));
  uvec2 Svz = sf_sub_n(pair_value(svzh, svzlo.x), mul3(dsv, dsz, inv_n));
  uvec2 Szz = sf_sub_n(pair_value(szzh, szzlo.x), mul3(dsz, dsz, inv_n));
  uvec2 sxx = times_hx(times_hx(Suu)), syy = times_hx(times_hx(Svv)),
        sxy = times_hx(times_hx(Suv));
  uvec2 sxz = times_hz(times_hx(Suz)), syz = times_hz(times_hx(Svz)),
        szz = times_hz(times_hz(sf_max(Szz, zero)));
  uvec2 A = sf_add_n(sxx, lambda), C = sf_add_n(syy, lambda);
  uvec2 inv_det = sf_div(one, sf_sub_n(sf_mul_n(A, C), sf_mul_n(sxy, sxy)));
  uvec2 a = sf_mul_n(sf_sub_n(sf_mul_n(C, sxz), sf_mul_n(sxy, syz)), inv_det);
  uvec2 b = sf_mul_n(sf_sub_n(sf_mul_n(A, syz), sf_mul_n(sxy, sxz)), inv_det);
  uvec2 fit = sf_add_n(sf_mul_n(a, sf_add_n(sf_mul_n(a, sxx), sf_mul_n(b, sxy))),
                       sf_mul_n(b, sf_add_n(sf_mul_n(a, sxy), sf_mul_n(b, syy))));
  uvec2 g2 = times_pow2(sf_add_n(sf_mul_n(a, sxz), sf_mul_n(b, syz)), 1);  // 2 (a sxz + b syz)
  uvec2 ssr = sf_max(zero, sf_add_n(sf_sub_n(szz, g2), fit));
  float f1 = sf_to_f32_n(times_hz(sf_mul_n(dsz, inv_n)));  // |mean| in [2^-44, 2^11] or 0
  float f2 = sf_sqrt_to_f32(sf_mul_n(szz, inv_n));
  float f4 = sf_sqrt_to_f32(sf_mul_n(ssr, inv_n));
  // height_range: max Z - min Z < 2^32 as an unsigned word, converted once (correctly rounded)
  // and scaled by 2^-20 exactly; the CPU's (double(max Z) - double(min Z)) * 2^-20 is exact in
  // double, so its float is the same correctly rounded value.
  float range = float(uint(zmax) - uint(zmin)) * (1.0 / 1048576.0);
  uint base = cell * F;
  features[base + 0] = float(n);
  features[base + 1] = f1;
  features[base + 2] = f2;
  features[base + 3] = range;
  features[base + 4] = f4;
  ext[cell] = ivec4(zmin, zmax, floatBitsToInt(f1), 0);
}
#endif
