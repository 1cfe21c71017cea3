// The body of cell_features_i32.comp (straight-line soft-double code: GPUs) and
// cell_features_i32_program.comp (VKT_SOFT_PROGRAM: the same operations as a step program run by
// one loop: CPU devices, where lavapipe builds it in well under a second instead of 20 s).
// CellFeaturePass picks one by DeviceInfo::paths; both give the CPU's bits.
#ifndef VKT_CELL_FEATURES_I32_GLSL
#define VKT_CELL_FEATURES_I32_GLSL
const uint F = 8;  // kCellFeatureCount
layout(std430, binding = 0) readonly buffer Moments { uvec4 mom[]; };  // cell_features_i32_moments
layout(std430, binding = 1) readonly buffer Work { uint work[4]; };    // work[3]: listed cells
layout(std430, binding = 2) writeonly buffer Features { float features[]; };
layout(std430, binding = 3) writeonly buffer Ext { int ext[]; };  // (min Z, max Z, mean, 0) per cell
// Per n < pc.table_n: the CPU's 1.0 / double(n) and double(n) * double(ridge) (host-computed, so
// its bits; larger n divide and multiply in soft double).
layout(std430, binding = 4) readonly buffer NTable { uvec4 ntab[]; };
layout(push_constant) uniform Push {
  uint table_n;
  uint pad;
  uvec2 hx;     // double(cell_m) / 65536 (exact)
  uvec2 ridge;  // double(ridge)
} pc;

// x * 2^32 for a double x that is an integer of at most 64 bits: exact, the exponent moved up
// (zero stays zero).
uvec2 times_2_32(uvec2 x) { return sf_is_zero(x) ? x : uvec2(x.x, x.y + (32u << 20)); }
// x * 2^k for a double x that is zero or normal with a normal result: exact, the exponent moved.
uvec2 times_pow2(uvec2 x, int k) { return sf_is_zero(x) ? x : uvec2(x.x, uint(int(x.y) + (k << 20))); }

// h * 2^32 + lo, h = floor(T / 2^32) (carry already moved up), lo = T mod 2^32: the CPU's
// pair_value.
uvec2 pair_value(uvec2 h, uint lo) {
  return sf_add(times_2_32(sf_from_i64(h)), sf_from_u32(lo));
}
// x * y * z, left to right
uvec2 mul3(uvec2 x, uvec2 y, uvec2 z) { return sf_mul(sf_mul(x, y), z); }

// features_from_moments (host/grid/cell_features.cpp) as a program of steps, each
//   r[d] = r[a] * r[b] + (or - with F_NEGQ) r[c] * r[e]   (three correctly rounded operations),
// or r[d] = r[a] / r[b] (F_DIV), or sqrt(r[a] * r[b]) (F_SQRT), then max(t, 0) (F_MAXT0,
// std::max(x, 0.0)) or max(0, t) (F_MAX0T, std::max(0.0, x)), run by one loop. Every CPU
// operation maps to one of these exactly: x * 1 = x, x + (-0) = x, x - y = x + (-y) and
// -(c * e) = (-c) * e hold bit for bit in binary64, so each step gives the CPU's bits. Why a
// loop: the lavapipe compiler inlines every soft-double call, and its pipeline build time grows
// with the number of call sites (20 s for the straight-line form of this shader, 0.6 s this
// way; it runs about 2x slower on lavapipe: perf/results/gpu-ready.md).
#define R_ONE 0u
#define R_NZ 1u  // -0
#define R_HZ 2u  // 2^-20
#define R_TWO 3u
#define R_DN 4u  // 4..16: the converted integers, in the order of ints[]
#define R_SU 5u
#define R_SV 6u
#define R_SZ 7u
#define R_SUU 8u
#define R_SVV 9u
#define R_SUV 10u
#define R_HUZ 11u  // 11..13: hi * 2^32 of the three pair_values
#define R_HVZ 12u
#define R_HZZ 13u
#define R_LUZ 14u
#define R_LVZ 15u
#define R_LZZ 16u
#define R_RIDGE 19u
#define R_INV_N 21u
#define R_HX 22u
#define R_T 23u  // scratch
#define R_T2 24u
// registers reused once their value is dead
#define R_SXX 25u
#define R_SYY 26u
#define R_SXY 27u
#define R_SXZ 28u
#define R_SYZ 29u
#define R_SZZ 30u
#define R_MEAN 14u
#define R_LAMBDA 15u
#define R_A 8u
#define R_C 9u
#define R_DET 10u
#define R_AN 11u
#define R_BN 12u
#define R_INV_DET 13u
#define R_ALPHA 10u
#define R_BETA 11u
#define R_W0 12u
#define R_W1 17u
#define R_G 23u
#define R_FIT 24u
#define R_SSR 23u
#define R_STD 25u
#define R_DIST 26u
#define F_NEGQ (1u << 25)
#define F_DIV (1u << 26)
#define F_SQRT (1u << 27)
#define F_MAXT0 (1u << 28)
#define F_MAX0T (1u << 29)
#define STEP(d, a, b, c, e, f) ((a) | ((b) << 5) | ((c) << 10) | ((e) << 15) | ((d) << 20) | (f))
#define MUL(d, a, b) STEP(d, a, b, R_NZ, R_ONE, 0u)         // a b + (-0) 1
#define ADD(d, a, b) STEP(d, a, R_ONE, b, R_ONE, 0u)        // a 1 + b 1
#define MULSUB(d, a, b, c, e) STEP(d, a, b, c, e, F_NEGQ)  // a b - c e
// inv_n (1 / n) and hx (cell_m / 65536) are loaded, not computed: the host's bits.
const uint STEPS = 46u;
const uint kProgram[STEPS] = uint[STEPS](
    // Suu = double(suu) - su su inv_n, Svv, Suv likewise (in place)
    MUL(R_T, R_SU, R_SU), MULSUB(R_SUU, R_SUU, R_ONE, R_T, R_INV_N),
    MUL(R_T, R_SV, R_SV), MULSUB(R_SVV, R_SVV, R_ONE, R_T, R_INV_N),
    MUL(R_T, R_SU, R_SV), MULSUB(R_SUV, R_SUV, R_ONE, R_T, R_INV_N),
    // Suz = pair_value(suz) - su sz inv_n, Svz, Szz likewise (in place in R_H*); max(Szz, 0)
    MUL(R_T, R_SU, R_SZ), ADD(R_T2, R_HUZ, R_LUZ), MULSUB(R_HUZ, R_T2, R_ONE, R_T, R_INV_N),
    MUL(R_T, R_SV, R_SZ), ADD(R_T2, R_HVZ, R_LVZ), MULSUB(R_HVZ, R_T2, R_ONE, R_T, R_INV_N),
    MUL(R_T, R_SZ, R_SZ), ADD(R_T2, R_HZZ, R_LZZ),
    STEP(R_HZZ, R_T2, R_ONE, R_T, R_INV_N, F_NEGQ | F_MAXT0),
    // sxx = Suu hx hx, syy, sxy; sxz = Suz hx hz, syz; szz = max(Szz, 0) hz hz
    MUL(R_T, R_SUU, R_HX), MUL(R_SXX, R_T, R_HX), MUL(R_T, R_SVV, R_HX), MUL(R_SYY, R_T, R_HX),
    MUL(R_T, R_SUV, R_HX), MUL(R_SXY, R_T, R_HX), MUL(R_T, R_HUZ, R_HX), MUL(R_SXZ, R_T, R_HZ),
    MUL(R_T, R_HVZ, R_HX), MUL(R_SYZ, R_T, R_HZ), MUL(R_T, R_HZZ, R_HZ), MUL(R_SZZ, R_T, R_HZ),
    // mean = sz inv_n hz, lambda = n ridge (height_range: cell_features_i32_moments, exactly)
    MUL(R_T, R_SZ, R_INV_N), MUL(R_MEAN, R_T, R_HZ), MUL(R_LAMBDA, R_DN, R_RIDGE),
    // A = sxx + lambda, C = syy + lambda; det = A C - sxy sxy; C sxz - sxy syz; A syz - sxy sxz
    ADD(R_A, R_SXX, R_LAMBDA), ADD(R_C, R_SYY, R_LAMBDA),
    MULSUB(R_DET, R_A, R_C, R_SXY, R_SXY), MULSUB(R_AN, R_C, R_SXZ, R_SXY, R_SYZ),
    MULSUB(R_BN, R_A, R_SYZ, R_SXY, R_SXZ),
    STEP(R_INV_DET, R_ONE, R_DET, R_NZ, R_ONE, F_DIV),  // inv_det = 1 / det
    MUL(R_ALPHA, R_AN, R_INV_DET), MUL(R_BETA, R_BN, R_INV_DET),  // a, b
    // fit = a (a sxx + b sxy) + b (a sxy + b syy); g = a sxz + b syz
    STEP(R_W0, R_ALPHA, R_SXX, R_BETA, R_SXY, 0u), STEP(R_W1, R_ALPHA, R_SXY, R_BETA, R_SYY, 0u),
    STEP(R_G, R_ALPHA, R_SXZ, R_BETA, R_SYZ, 0u), STEP(R_FIT, R_ALPHA, R_W0, R_BETA, R_W1, 0u),
    // ssr = max(0, szz - 2 g + fit)
    MULSUB(R_T, R_SZZ, R_ONE, R_TWO, R_G), STEP(R_SSR, R_T, R_ONE, R_FIT, R_ONE, F_MAX0T),
    // height_std = sqrt(szz inv_n), height_disturbance = sqrt(ssr inv_n)
    STEP(R_STD, R_SZZ, R_INV_N, R_NZ, R_ONE, F_SQRT),
    STEP(R_DIST, R_SSR, R_INV_N, R_NZ, R_ONE, F_SQRT));
// mean_height, height_std, height_disturbance
const uint kOutputs[3] = uint[3](R_MEAN, R_STD, R_DIST);

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= work[3]) return;
  uint m = i * 6u;
  uvec4 m0 = mom[m], m1 = mom[m + 1u], m2 = mom[m + 2u], m3 = mom[m + 3u], m4 = mom[m + 4u],
        m5 = mom[m + 5u];
  uint cell = m0.x, n = m0.y;  // n >= 1
  uvec2 su = m0.zw, sv = m1.xy, sz = m1.zw, suu = m2.xy, svv = m2.zw, suv = m3.xy;
  uvec2 suzh = m3.zw, svzh = m4.xy, szzh = m4.zw;
  const uvec2 one = uvec2(0u, 0x3ff00000u);
  uvec2 dn = sf_from_u32(n), inv_n, lambda;
  if (n < pc.table_n) {
    uvec4 t = ntab[n];
    inv_n = t.xy;
    lambda = t.zw;
  } else {
    inv_n = sf_div(one, dn);
    lambda = sf_mul(dn, pc.ridge);
  }
  float f1, f2, f4;
#ifdef VKT_SOFT_PROGRAM
  {
    // The integers converted to double (each < 2^63 in magnitude, where from_i64 equals
    // from_u64): n, the sums, the (hi, lo) halves of the three pair_values (hi = floor(T / 2^32)
    // with the low halves' carry, lo = T mod 2^32).
    uvec2 ints[13] = uvec2[13](uvec2(n, 0u), su, sv, sz, suu, svv, suv, suzh, svzh, szzh,
                               uvec2(m5.x, 0u), uvec2(m5.y, 0u), uvec2(m5.z, 0u));
    uvec2 r[32];
    r[R_ONE] = one;
    r[R_NZ] = uvec2(0u, 0x80000000u);
    r[R_HZ] = uvec2(0u, 0x3eb00000u);
    r[R_TWO] = uvec2(0u, 0x40000000u);
    [[dont_unroll]] for (int k = 0; k < 13; ++k) r[R_DN + k] = sf_from_i64(ints[k]);
    [[dont_unroll]] for (int k = 0; k < 3; ++k) r[R_HUZ + k] = times_2_32(r[R_HUZ + k]);
    r[R_RIDGE] = pc.ridge;
    r[R_INV_N] = inv_n;
    r[R_HX] = pc.hx;
    [[dont_unroll]] for (uint s = 0u; s < STEPS; ++s) {
      uint op = kProgram[s];
      uvec2 x = r[op & 31u], y = r[(op >> 5) & 31u];
      uvec2 p = sf_mul(x, y), q = sf_mul(r[(op >> 10) & 31u], r[(op >> 15) & 31u]);
      if ((op & F_NEGQ) != 0u) q = sf_neg(q);
      uvec2 t = sf_add(p, q);
      if ((op & F_DIV) != 0u) t = sf_div(x, y);
      if ((op & F_SQRT) != 0u) t = sf_sqrt(p);
      if ((op & F_MAXT0) != 0u) t = sf_max(t, uvec2(0u));
      if ((op & F_MAX0T) != 0u) t = sf_max(uvec2(0u), t);
      r[(op >> 20) & 31u] = t;
    }
    float out32[3];
    [[dont_unroll]] for (int k = 0; k < 3; ++k) out32[k] = sf_to_f32(r[kOutputs[k]]);
    f1 = out32[0];
    f2 = out32[1];
    f4 = out32[2];
  }
#else
  {
    // The straight-line form: every operation its own call site (fastest to run where the
    // compiler branches per wavefront, slow to build on lavapipe).
    const uvec2 two = uvec2(0u, 0x40000000u), zero = uvec2(0u);
    const uvec2 hz = uvec2(0u, 0x3eb00000u);  // 2^-20
    uvec2 dsu = sf_from_u64(su), dsv = sf_from_u64(sv), dsz = sf_from_i64(sz);
    uvec2 Suu = sf_sub(sf_from_u64(suu), mul3(dsu, dsu, inv_n));
    uvec2 Svv = sf_sub(sf_from_u64(svv), mul3(dsv, dsv, inv_n));
    uvec2 Suv = sf_sub(sf_from_u64(suv), mul3(dsu, dsv, inv_n));
    uvec2 Suz = sf_sub(pair_value(suzh, m5.x), mul3(dsu, dsz, inv_n));
    uvec2 Svz = sf_sub(pair_value(svzh, m5.y), mul3(dsv, dsz, inv_n));
    uvec2 Szz = sf_sub(pair_value(szzh, m5.z), mul3(dsz, dsz, inv_n));
    uvec2 hx = pc.hx;
    uvec2 sxx = mul3(Suu, hx, hx), syy = mul3(Svv, hx, hx), sxy = mul3(Suv, hx, hx);
    uvec2 sxz = mul3(Suz, hx, hz), syz = mul3(Svz, hx, hz), szz = mul3(sf_max(Szz, zero), hz, hz);
    uvec2 A = sf_add(sxx, lambda), C = sf_add(syy, lambda);
    uvec2 inv_det = sf_div(one, sf_sub(sf_mul(A, C), sf_mul(sxy, sxy)));
    uvec2 a = sf_mul(sf_sub(sf_mul(C, sxz), sf_mul(sxy, syz)), inv_det);
    uvec2 b = sf_mul(sf_sub(sf_mul(A, syz), sf_mul(sxy, sxz)), inv_det);
    uvec2 fit = sf_add(sf_mul(a, sf_add(sf_mul(a, sxx), sf_mul(b, sxy))),
                       sf_mul(b, sf_add(sf_mul(a, sxy), sf_mul(b, syy))));
    uvec2 ssr = sf_max(
        zero, sf_add(sf_sub(szz, sf_mul(two, sf_add(sf_mul(a, sxz), sf_mul(b, syz)))), fit));
    f1 = sf_to_f32(mul3(dsz, inv_n, hz));
    f2 = sf_to_f32(sf_sqrt(sf_mul(szz, inv_n)));
    f4 = sf_to_f32(sf_sqrt(sf_mul(ssr, inv_n)));
  }
#endif
  uint base = cell * F;
  features[base + 1] = f1;
  features[base + 2] = f2;
  features[base + 4] = f4;
  ext[cell * 4u + 2u] = floatBitsToInt(f1);
}
#endif
