// SPDX-License-Identifier: Apache-2.0
// IEEE 754 binary64 arithmetic on 32-bit integers, correctly rounded (round to nearest, ties to
// even, subnormals included), for devices without shaderFloat64 / shaderInt64. A double is a
// uvec2 of its bits: .x the low word, .y the high word (sign, 11 exponent bits, 20 fraction
// bits). Correct rounding makes every operation's result unique, so these give the host's
// double results bit for bit (host/grid's CPU reference is compiled with -ffp-contract=off).
// The algorithms are those of Berkeley SoftFloat 3 (roundPackToF64, addMags/subMags, mul),
// with restoring long division and a digit-by-digit square root. NaN payloads are not kept (a
// NaN result is the default quiet NaN); the grid's inputs are finite.
//
// Written in the common subset of GLSL and C++ (tests/grid/soft_f64_test.cpp includes it with
// glm's uvec2 and checks it against the host's double on millions of operands): no out
// parameters, no shifts by 32 or more. Four primitives differ between the two: sf_clz32
// (leading zeros of a nonzero uint), sf_mul32 (32 x 32 -> 64 bits as uvec2(lo, hi)) and the
// float bit casts sf_f32_bits / sf_f32_from_bits; a C++ includer defines them itself.
#ifndef VKT_SOFT_F64_GLSL
#define VKT_SOFT_F64_GLSL

#ifdef VULKAN
int sf_clz32(uint x) { return 31 - findMSB(x); }
uvec2 sf_mul32(uint a, uint b) {
  uint hi, lo;
  umulExtended(a, b, hi, lo);
  return uvec2(lo, hi);
}
uint sf_f32_bits(float f) { return floatBitsToUint(f); }
float sf_f32_from_bits(uint b) { return uintBitsToFloat(b); }
#endif
// (sf_sqrt_to_f32 also uses float sqrt and round, which C++'s <cmath> provides too: any
// approximation does, the result is corrected exactly.)

// ---- 64-bit unsigned integers as uvec2(lo, hi) ------------------------------------------------
uvec2 u64_add(uvec2 a, uvec2 b) {
  uint lo = a.x + b.x;
  return uvec2(lo, a.y + b.y + (lo < a.x ? 1u : 0u));
}
uvec2 u64_sub(uvec2 a, uvec2 b) { return uvec2(a.x - b.x, a.y - b.y - (a.x < b.x ? 1u : 0u)); }
bool u64_lt(uvec2 a, uvec2 b) { return a.y < b.y || (a.y == b.y && a.x < b.x); }
bool u64_is_zero(uvec2 a) { return (a.x | a.y) == 0u; }
// 0 <= s < 64
uvec2 u64_shl(uvec2 a, int s) {
  if (s == 0) return a;
  if (s >= 32) return uvec2(0u, a.x << uint(s - 32));
  return uvec2(a.x << uint(s), (a.y << uint(s)) | (a.x >> uint(32 - s)));
}
uvec2 u64_shr(uvec2 a, int s) {
  if (s == 0) return a;
  if (s >= 32) return uvec2(a.y >> uint(s - 32), 0u);
  return uvec2((a.x >> uint(s)) | (a.y << uint(32 - s)), a.y >> uint(s));
}
// Shift right by s >= 0, the bits shifted out ORed into bit 0 (SoftFloat's shiftRightJam64).
uvec2 u64_shr_jam(uvec2 a, int s) {
  if (s == 0) return a;
  if (s >= 64) return uvec2(u64_is_zero(a) ? 0u : 1u, 0u);
  uvec2 r = u64_shr(a, s);
  bool lost = !u64_is_zero(u64_sub(a, u64_shl(r, s)));
  return uvec2(r.x | (lost ? 1u : 0u), r.y);
}
int u64_clz(uvec2 a) {
  if (a.y != 0u) return sf_clz32(a.y);
  if (a.x != 0u) return 32 + sf_clz32(a.x);
  return 64;
}

// ---- binary64 fields -----------------------------------------------------------------------
const uvec2 SF_NAN = uvec2(0u, 0x7ff80000u);
bool sf_sign(uvec2 a) { return (a.y >> 31) != 0u; }
int sf_exp(uvec2 a) { return int((a.y >> 20) & 0x7ffu); }
uvec2 sf_frac(uvec2 a) { return uvec2(a.x, a.y & 0xfffffu); }
bool sf_is_nan(uvec2 a) { return sf_exp(a) == 0x7ff && !u64_is_zero(sf_frac(a)); }
bool sf_is_zero(uvec2 a) { return (a.x | (a.y & 0x7fffffffu)) == 0u; }
uvec2 sf_neg(uvec2 a) { return uvec2(a.x, a.y ^ 0x80000000u); }
// sign, biased exponent (0..0x7ff) and 52-bit fraction -> bits, the fraction ADDED (SoftFloat's
// packToF64UI: a significand's leading 1 at bit 52 carries into the exponent).
uvec2 sf_pack(bool sign, int ex, uvec2 sig) {
  return u64_add(uvec2(0u, (sign ? 0x80000000u : 0u) + (uint(ex) << 20)), sig);
}
uvec2 sf_inf(bool sign) { return sf_pack(sign, 0x7ff, uvec2(0u)); }

// The value sig * 2^(ex - 0x43c) (sig's leading 1 at bit 62, i.e. ex = biased exponent - 1),
// rounded to nearest even (SoftFloat's roundPackToF64).
uvec2 sf_round_pack(bool sign, int ex, uvec2 sig) {
  uint round_bits = sig.x & 0x3ffu;
  if (ex < 0) {
    sig = u64_shr_jam(sig, -ex);
    ex = 0;
    round_bits = sig.x & 0x3ffu;
  } else if (ex > 0x7fd || (ex == 0x7fd && !u64_lt(u64_add(sig, uvec2(0x200u, 0u)),
                                                       uvec2(0u, 0x80000000u)))) {
    return sf_inf(sign);
  }
  sig = u64_shr(u64_add(sig, uvec2(0x200u, 0u)), 10);
  if (round_bits == 0x200u) sig.x &= ~1u;  // a tie: to even
  if (u64_is_zero(sig)) ex = 0;
  return sf_pack(sign, ex, sig);
}
// As sf_round_pack for any nonzero sig (SoftFloat's normRoundPackToF64).
uvec2 sf_norm_round_pack(bool sign, int ex, uvec2 sig) {
  int shift = u64_clz(sig) - 1;
  ex -= shift;
  if (shift >= 10 && ex >= 0 && ex < 0x7fd)
    return sf_pack(sign, u64_is_zero(sig) ? 0 : ex, u64_shl(sig, shift - 10));
  return sf_round_pack(sign, ex, u64_shl(sig, shift));
}

// ---- conversions ---------------------------------------------------------------------------
uvec2 sf_from_u64(uvec2 a) {
  if (u64_is_zero(a)) return uvec2(0u);
  if ((a.y >> 31) != 0u) return sf_round_pack(false, 0x43d, u64_shr_jam(a, 1));
  return sf_norm_round_pack(false, 0x43c, a);
}
// a: two's complement 64-bit integer
uvec2 sf_from_i64(uvec2 a) {
  bool neg = (a.y >> 31) != 0u;
  uvec2 mag = neg ? u64_sub(uvec2(0u), a) : a;
  if ((mag.y >> 31) != 0u) return sf_round_pack(neg, 0x43d, u64_shr_jam(mag, 1));
  if (u64_is_zero(mag)) return uvec2(0u);
  return sf_norm_round_pack(neg, 0x43c, mag);
}
uvec2 sf_from_u32(uint a) { return sf_from_u64(uvec2(a, 0u)); }
uvec2 sf_from_i32(int a) { return sf_from_i64(uvec2(uint(a), a < 0 ? 0xffffffffu : 0u)); }

uvec2 sf_from_f32(float f) {
  uint b = sf_f32_bits(f);
  bool sign = (b >> 31) != 0u;
  int e = int((b >> 23) & 0xffu);
  uint m = b & 0x7fffffu;
  if (e == 0xff) return m != 0u ? SF_NAN : sf_inf(sign);
  if (e == 0) {
    if (m == 0u) return sf_pack(sign, 0, uvec2(0u));
    int s = sf_clz32(m) - 8;  // normalise the subnormal: leading 1 to bit 23
    m = (m << uint(s)) & 0x7fffffu;
    e = 1 - s;
  }
  return sf_pack(sign, e + 0x380, u64_shl(uvec2(m, 0u), 29));
}

float sf_to_f32(uvec2 a) {
  bool sign = sf_sign(a);
  int e = sf_exp(a);
  uvec2 frac = sf_frac(a);
  if (e == 0x7ff)
    return sf_f32_from_bits(!u64_is_zero(frac) ? 0x7fc00000u
                                               : ((sign ? 0x80000000u : 0u) | 0x7f800000u));
  uint sig = u64_shr_jam(frac, 22).x;  // 30 bits and a sticky bit
  if (e == 0 && sig == 0u) return sf_f32_from_bits(sign ? 0x80000000u : 0u);
  sig |= 0x40000000u;
  e -= 0x381;
  // SoftFloat's roundPackToF32
  uint round_bits = sig & 0x7fu;
  if (e < 0) {
    int s = -e;
    uint r = s >= 32 ? (sig != 0u ? 1u : 0u)
                     : ((sig >> uint(s)) | ((sig << uint((32 - s) & 31)) != 0u ? 1u : 0u));
    sig = r;
    e = 0;
    round_bits = sig & 0x7fu;
  } else if (e > 0xfd || (e == 0xfd && sig + 0x40u >= 0x80000000u)) {
    return sf_f32_from_bits((sign ? 0x80000000u : 0u) | 0x7f800000u);
  }
  sig = (sig + 0x40u) >> 7;
  if (round_bits == 0x40u) sig &= ~1u;
  if (sig == 0u) e = 0;
  return sf_f32_from_bits((sign ? 0x80000000u : 0u) + (uint(e) << 23) + sig);
}

// ---- arithmetic ----------------------------------------------------------------------------
const uvec2 SF_HIDDEN = uvec2(0u, 0x100000u);  // 2^52

uvec2 sf_add_mags(uvec2 a, uvec2 b, bool sign) {
  int ea = sf_exp(a), eb = sf_exp(b);
  uvec2 sa = sf_frac(a), sb = sf_frac(b);
  int d = ea - eb;
  if (d == 0) {
    if (ea == 0) return u64_add(a, sb);
    if (ea == 0x7ff) return u64_is_zero(sa) && u64_is_zero(sb) ? a : SF_NAN;
    uvec2 s = u64_shl(u64_add(u64_add(uvec2(0u, 0x200000u), sa), sb), 9);
    return sf_round_pack(sign, ea, s);
  }
  sa = u64_shl(sa, 9);
  sb = u64_shl(sb, 9);
  int ez;
  if (d < 0) {
    if (eb == 0x7ff) return u64_is_zero(sb) ? sf_inf(sign) : SF_NAN;
    ez = eb;
    sa = ea != 0 ? u64_add(sa, uvec2(0u, 0x20000000u)) : u64_shl(sa, 1);
    sa = u64_shr_jam(sa, -d);
  } else {
    if (ea == 0x7ff) return u64_is_zero(sa) ? a : SF_NAN;
    ez = ea;
    sb = eb != 0 ? u64_add(sb, uvec2(0u, 0x20000000u)) : u64_shl(sb, 1);
    sb = u64_shr_jam(sb, d);
  }
  uvec2 s = u64_add(u64_add(uvec2(0u, 0x20000000u), sa), sb);
  if (u64_lt(s, uvec2(0u, 0x40000000u))) {
    --ez;
    s = u64_shl(s, 1);
  }
  return sf_round_pack(sign, ez, s);
}

uvec2 sf_sub_mags(uvec2 a, uvec2 b, bool sign) {
  int ea = sf_exp(a), eb = sf_exp(b);
  uvec2 sa = sf_frac(a), sb = sf_frac(b);
  int d = ea - eb;
  if (d == 0) {
    if (ea == 0x7ff) return SF_NAN;  // inf - inf or a NaN
    if (sa == sb) return uvec2(0u);  // x - x = +0
    if (ea != 0) --ea;
    uvec2 diff;
    if (u64_lt(sa, sb)) {
      sign = !sign;
      diff = u64_sub(sb, sa);
    } else {
      diff = u64_sub(sa, sb);
    }
    int shift = u64_clz(diff) - 11;
    int ez = ea - shift;
    if (ez < 0) {
      shift = ea;
      ez = 0;
    }
    return sf_pack(sign, ez, u64_shl(diff, shift));
  }
  sa = u64_shl(sa, 10);
  sb = u64_shl(sb, 10);
  int ez;
  uvec2 s;
  if (d < 0) {
    sign = !sign;
    if (eb == 0x7ff) return u64_is_zero(sb) ? sf_inf(sign) : SF_NAN;
    sa = ea != 0 ? u64_add(sa, uvec2(0u, 0x40000000u)) : u64_add(sa, sa);
    sa = u64_shr_jam(sa, -d);
    sb = uvec2(sb.x, sb.y | 0x40000000u);
    ez = eb;
    s = u64_sub(sb, sa);
  } else {
    if (ea == 0x7ff) return u64_is_zero(sa) ? a : SF_NAN;
    sb = eb != 0 ? u64_add(sb, uvec2(0u, 0x40000000u)) : u64_add(sb, sb);
    sb = u64_shr_jam(sb, d);
    sa = uvec2(sa.x, sa.y | 0x40000000u);
    ez = ea;
    s = u64_sub(sa, sb);
  }
  return sf_norm_round_pack(sign, ez - 1, s);
}

uvec2 sf_add(uvec2 a, uvec2 b) {
  return sf_sign(a) == sf_sign(b) ? sf_add_mags(a, b, sf_sign(a)) : sf_sub_mags(a, b, sf_sign(a));
}
uvec2 sf_sub(uvec2 a, uvec2 b) { return sf_add(a, sf_neg(b)); }

// A nonzero finite operand's significand with its leading 1 at bit 52, and its exponent (a
// subnormal's goes below 1); e is the operand's exponent field.
uvec2 sf_norm_sig(uvec2 a, int e) {
  uvec2 f = sf_frac(a);
  return e != 0 ? u64_add(f, SF_HIDDEN) : u64_shl(f, u64_clz(f) - 11);
}
int sf_norm_exp(uvec2 a, int e) { return e != 0 ? e : 12 - u64_clz(sf_frac(a)); }

// The high 64 bits of a * b (a, b < 2^64), bit 0 ORed with whether the low 64 bits are nonzero.
uvec2 u64_mul_hi_jam(uvec2 a, uvec2 b) {
  uvec2 p00 = sf_mul32(a.x, b.x), p01 = sf_mul32(a.x, b.y), p10 = sf_mul32(a.y, b.x),
        p11 = sf_mul32(a.y, b.y);
  // words w0..w3 of the 128-bit product
  uvec2 mid = u64_add(uvec2(p00.y, 0u), uvec2(p01.x, 0u));
  mid = u64_add(mid, uvec2(p10.x, 0u));  // word 1 in mid.x, carry into word 2 in mid.y
  uvec2 hi = u64_add(p11, uvec2(p01.y, 0u));
  hi = u64_add(hi, uvec2(p10.y, 0u));
  hi = u64_add(hi, uvec2(mid.y, 0u));
  bool low_nonzero = (p00.x | mid.x) != 0u;
  return uvec2(hi.x | (low_nonzero ? 1u : 0u), hi.y);
}

uvec2 sf_mul(uvec2 a, uvec2 b) {
  bool sign = sf_sign(a) != sf_sign(b);
  int ea = sf_exp(a), eb = sf_exp(b);
  if (sf_is_nan(a) || sf_is_nan(b)) return SF_NAN;
  if (ea == 0x7ff || eb == 0x7ff) return sf_is_zero(a) || sf_is_zero(b) ? SF_NAN : sf_inf(sign);
  if (sf_is_zero(a) || sf_is_zero(b)) return sf_pack(sign, 0, uvec2(0u));
  uvec2 sa = u64_shl(sf_norm_sig(a, ea), 10), sb = u64_shl(sf_norm_sig(b, eb), 11);
  int ez = sf_norm_exp(a, ea) + sf_norm_exp(b, eb) - 0x3ff;
  uvec2 s = u64_mul_hi_jam(sa, sb);
  if (u64_lt(s, uvec2(0u, 0x40000000u))) {
    --ez;
    s = u64_shl(s, 1);
  }
  return sf_round_pack(sign, ez, s);
}

uvec2 sf_div(uvec2 a, uvec2 b) {
  bool sign = sf_sign(a) != sf_sign(b);
  int ea = sf_exp(a), eb = sf_exp(b);
  if (sf_is_nan(a) || sf_is_nan(b)) return SF_NAN;
  if (ea == 0x7ff) return eb == 0x7ff ? SF_NAN : sf_inf(sign);
  if (eb == 0x7ff) return sf_pack(sign, 0, uvec2(0u));
  if (sf_is_zero(b)) return sf_is_zero(a) ? SF_NAN : sf_inf(sign);
  if (sf_is_zero(a)) return sf_pack(sign, 0, uvec2(0u));
  uvec2 sa = sf_norm_sig(a, ea), sb = sf_norm_sig(b, eb);
  int ez = sf_norm_exp(a, ea) - sf_norm_exp(b, eb) + 0x3fe;
  if (u64_lt(sa, sb)) {
    --ez;
    sa = u64_shl(sa, 1);
  }
  // sb <= sa < 2 sb: 55 quotient bits of sa / sb (leading 1 at bit 54), restoring division; the
  // 53 result bits, the round bit and one more, the remainder as a sticky bit, placed as
  // sf_round_pack wants them (leading 1 at bit 62).
  uvec2 q = uvec2(0u), rem = sa;
  for (int i = 0; i < 55; ++i) {
    q = uvec2(q.x << 1, (q.y << 1) | (q.x >> 31));
    if (!u64_lt(rem, sb)) {
      rem = u64_sub(rem, sb);
      q.x |= 1u;
    }
    rem = uvec2(rem.x << 1, (rem.y << 1) | (rem.x >> 31));
  }
  q = uvec2(q.x << 8, (q.y << 8) | (q.x >> 24));
  if (!u64_is_zero(rem)) q.x |= 1u;
  return sf_round_pack(sign, ez, q);
}

// Bit p of a (0 for p < 0).
uint u64_bit(uvec2 a, int p) {
  if (p < 0) return 0u;
  return p >= 32 ? (a.y >> uint(p - 32)) & 1u : (a.x >> uint(p)) & 1u;
}

uvec2 sf_sqrt(uvec2 a) {
  bool sign = sf_sign(a);
  int e = sf_exp(a);
  if (sf_is_nan(a)) return SF_NAN;
  if (sf_is_zero(a)) return a;  // sqrt(-0) = -0
  if (sign) return SF_NAN;
  if (e == 0x7ff) return a;
  uvec2 sig = sf_norm_sig(a, e);
  int E = sf_norm_exp(a, e) - 0x3ff;  // a = sig * 2^(E - 52)
  // N = sig * 2^s with s = 56 (E even) or 57 (E odd): sqrt(N) in [2^54, 2^55); 55 root bits
  // digit by digit, 2 radicand bits per step; never a tie, so the remainder is a sticky bit.
  int odd = E & 1;
  int s = 56 + odd;
  int half_e = (E - odd) / 2;
  // The radicand's bits 2k+1-s and 2k-s for k = 54..0, two per step from the top of t: sig
  // shifted so that its bit 109-s (k = 54's first bit) is bit 63 (zeros below sig's bit 0).
  uvec2 t = u64_shl(sig, s - 46);
  uvec2 root = uvec2(0u), rem = uvec2(0u);
  for (int k = 54; k >= 0; --k) {
    uint two = t.y >> 30;
    t = uvec2(t.x << 2, (t.y << 2) | (t.x >> 30));
    rem = u64_add(uvec2(rem.x << 2, (rem.y << 2) | (rem.x >> 30)), uvec2(two, 0u));
    uvec2 trial = uvec2((root.x << 2) | 1u, (root.y << 2) | (root.x >> 30));
    root = uvec2(root.x << 1, (root.y << 1) | (root.x >> 31));
    if (!u64_lt(rem, trial)) {
      rem = u64_sub(rem, trial);
      root.x |= 1u;
    }
  }
  uvec2 s62 = u64_shl(root, 8);
  if (!u64_is_zero(rem)) s62.x |= 1u;
  return sf_round_pack(false, half_e + 0x3fe, s62);
}


// ---- lean operations for a known domain ------------------------------------------------------
// sf_mul_n, sf_add_n, sf_sub_n: the same correctly rounded results as sf_mul, sf_add, sf_sub
// when both operands are zero or normal (finite) and the exact result is zero or of normal
// magnitude (no overflow, no subnormal result), without the special-case code. On llvmpipe,
// which runs every branch of a shader under a lane mask, that code costs as much as the
// arithmetic. The grid's features stay far inside that domain (cell_features.comp's
// cell_features_i32 variant).

// Round sig (leading 1 at bit 62, bits below 10 the round and sticky bits) to nearest even
// and pack with ex = biased exponent - 1 (sf_round_pack for a normal, finite result).
uvec2 sf_round_pack_n(uint sign, int ex, uvec2 sig) {
  uint round_bits = sig.x & 0x3ffu;
  uint lo = sig.x + 0x200u;
  uint hi = sig.y + (lo < sig.x ? 1u : 0u);
  uvec2 r = uvec2((lo >> 10) | (hi << 22), hi >> 10);
  if (round_bits == 0x200u) r.x &= ~1u;  // a tie: to even
  return u64_add(uvec2(0u, sign + (uint(ex) << 20)), r);
}

uvec2 sf_mul_n(uvec2 a, uvec2 b) {
  uint sign = (a.y ^ b.y) & 0x80000000u;
  int ez = sf_exp(a) + sf_exp(b) - 0x3ff;
  // significands with the hidden bit, at bits 62 and 63: the 128-bit product's high half is in
  // [2^61, 2^63), the low half a sticky bit
  uint ah = (a.y & 0xfffffu) | 0x100000u, bh = (b.y & 0xfffffu) | 0x100000u;
  uvec2 sa = uvec2(a.x << 10, (ah << 10) | (a.x >> 22)), sb = uvec2(b.x << 11, (bh << 11) | (b.x >> 21));
  uvec2 s = u64_mul_hi_jam(sa, sb);
  if (s.y < 0x40000000u) {
    --ez;
    s = uvec2(s.x << 1, (s.y << 1) | (s.x >> 31));
  }
  uvec2 r = sf_round_pack_n(sign, ez, s);
  return sf_is_zero(a) || sf_is_zero(b) ? uvec2(0u, sign) : r;
}

uvec2 sf_add_n(uvec2 a, uvec2 b) {
  // x the operand of larger magnitude, y the other
  bool swap = u64_lt(uvec2(a.x, a.y & 0x7fffffffu), uvec2(b.x, b.y & 0x7fffffffu));
  uvec2 x = swap ? b : a, y = swap ? a : b;
  int ex = sf_exp(x), ey = sf_exp(y);
  // significands with the hidden bit at bit 61
  uint xh = (x.y & 0xfffffu) | 0x100000u, yh = (y.y & 0xfffffu) | 0x100000u;
  uvec2 sx = uvec2(x.x << 9, (xh << 9) | (x.x >> 23)), sy = uvec2(y.x << 9, (yh << 9) | (y.x >> 23));
  sy = u64_shr_jam(sy, ex - ey);
  bool subtract = ((x.y ^ y.y) >> 31) != 0u;
  // a sum in [2^61, 2^63); a difference in (0, 2^62), exact when it cancels (ex - ey <= 1)
  uvec2 s = subtract ? u64_sub(sx, sy) : u64_add(sx, sy);
  int k = u64_clz(s) - 1;  // to leading bit 62: a left shift keeps the sticky bit nonzero
  uvec2 r = sf_round_pack_n(x.y & 0x80000000u, ex - k, u64_shl(s, k));
  if (u64_is_zero(s)) r = uvec2(0u);                             // x + (-x) = +0
  if (sf_is_zero(y)) r = sf_is_zero(x) ? uvec2(0u, a.y & b.y & 0x80000000u) : x;  // 0s' signs
  return r;
}
uvec2 sf_sub_n(uvec2 a, uvec2 b) { return sf_add_n(a, sf_neg(b)); }

// sf_from_i64 for |a| < 2^63 (a two's complement 64-bit integer) and sf_from_u64 for a < 2^63:
// one path, the leading bit moved to bit 62 and rounded (exact below 2^53: the round bits are 0).
uvec2 sf_from_i64_n(uvec2 a) {
  bool neg = (a.y >> 31) != 0u;
  uvec2 mag = neg ? u64_sub(uvec2(0u), a) : a;
  int k = u64_clz(mag) - 1;
  uvec2 r = sf_round_pack_n(neg ? 0x80000000u : 0u, 0x43c - k, u64_shl(mag, k));
  return u64_is_zero(mag) ? uvec2(0u) : r;
}
uvec2 sf_from_u64_n(uvec2 a) { return sf_from_i64_n(a); }
uvec2 sf_from_i32_n(int a) { return sf_from_i64_n(uvec2(uint(a), a < 0 ? 0xffffffffu : 0u)); }

// sf_to_f32 for a zero or a double with 2^-126 <= |a| and a finite float: the
// 53-bit significand's top 24 bits, rounded to nearest even on the 29 below.
float sf_to_f32_n(uvec2 a) {
  uint sign = a.y & 0x80000000u;
  uint m = (((a.y & 0xfffffu) | 0x100000u) << 3) | (a.x >> 29);  // leading 1 at bit 23
  uint rest = a.x & 0x1fffffffu;
  bool up = rest > 0x10000000u || (rest == 0x10000000u && (m & 1u) != 0u);
  uint bits = sign + (uint(sf_exp(a) - 897) << 23) + m + (up ? 1u : 0u);
  return sf_f32_from_bits(sf_is_zero(a) ? sign : bits);
}

// float(sqrt(x)): the float of the correctly rounded double square root (sf_to_f32(sf_sqrt(x))),
// for x >= 0 zero or normal, without the 55-step root. With x = M 2^E (M the 53-bit significand)
// and N = M 2^t, t = E mod 2: sqrt(x) = sqrt(N) 2^((E - t) / 2), sqrt(N) in [2^26, 2^27). The
// integer root r = floor(sqrt(N)) and N - r^2 come from a float seed, one Newton step and an
// exact fix-up; the float keeps r's top 24 bits. Rounding the double first moves the result
// only where the double lands on a float midpoint m = 8 q + 4 without sqrt(N) being one: the
// double's ulp is 2^-26, so that needs |sqrt(N) - m| <= 2^-27, i.e. |N - m^2| <= 2^-27 (sqrt(N) +
// m) < 2: N = m^2 + 1 (r = m, N - r^2 = 1) or N = m^2 - 1 (r = m - 1, N - r^2 = 2 r); those are
// ties (to even), as for N = m^2. Float results outside the normal range, and x < 0, take
// sf_sqrt + sf_to_f32 (on llvmpipe a masked-off call costs one step of its root loop).
float sf_sqrt_to_f32(uvec2 x) {
  int E = sf_exp(x) - 1075;
  int t = E & 1;
  uvec2 N = uvec2(x.x, (x.y & 0xfffffu) | 0x100000u);
  if (t != 0) N = uvec2(N.x << 1, (N.y << 1) | (N.x >> 31));  // [2^52, 2^54)
  uint r = uint(sqrt(float(N.y) * 4294967296.0 + float(N.x)));  // within a few units
  uvec2 d = u64_sub(N, sf_mul32(r, r));
  float fd = float(int(d.y)) * 4294967296.0 + float(d.x);
  r = uint(int(r) + int(round(fd / (2.0 * float(r)))));  // floor(sqrt(N)) or one more
  int rem = int(N.x - r * r);                            // N - r^2, |.| < 2^29: exact mod 2^32
  if (rem < 0) {
    r -= 1u;
    rem += int(2u * r + 1u);
  }
  if (rem > int(2u * r)) {
    rem -= int(2u * r + 1u);
    r += 1u;
  }
  uint low = r & 7u, q = r >> 3;
  bool tie = (low == 4u && rem <= 1) || (low == 3u && rem == int(2u * r));
  bool up = tie ? (q & 1u) != 0u : (low > 4u || (low == 4u && rem > 1));
  int fe = 153 + ((E - t) >> 1);  // the float's biased exponent for q in [2^23, 2^24)
  float f = sf_f32_from_bits((uint(fe - 1) << 23) + q + (up ? 1u : 0u));
  if (sf_is_zero(x)) f = sf_f32_from_bits(x.y & 0x80000000u);  // sqrt(-0) = -0
  else if (fe < 1 || fe > 253 || sf_sign(x)) f = sf_to_f32(sf_sqrt(x));
  return f;
}

// a < b (false when either is NaN; -0 == +0).
bool sf_lt(uvec2 a, uvec2 b) {
  if (sf_is_nan(a) || sf_is_nan(b)) return false;
  bool na = sf_sign(a), nb = sf_sign(b);
  if (na != nb) return na && !(sf_is_zero(a) && sf_is_zero(b));
  return a != b && (na != u64_lt(a, b));
}
// std::max(a, b): b if a < b, else a.
uvec2 sf_max(uvec2 a, uvec2 b) { return sf_lt(a, b) ? b : a; }

#endif
