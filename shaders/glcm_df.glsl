// SPDX-License-Identifier: Apache-2.0
// Float-float ("double-float", two-float) arithmetic for glcm_features.comp: a value is
// vec2(hi, lo) with hi + lo exact and |lo| <= ulp(hi) / 2, about 48 significant bits, from
// float operations only (no shaderFloat64). Error-free transformations: Knuth's TwoSum,
// Dekker's split and TwoProduct (no fma, whose fusion is not guaranteed); `precise` keeps the
// compiler from reassociating or contracting them. After Dekker (1971), Shewchuk (1997), and
// the double-double algorithms of Hida, Li and Bailey's QD library.
#ifndef VKT_GLCM_DF_GLSL
#define VKT_GLCM_DF_GLSL

vec2 df_two_sum(float a, float b) {
  precise float s = a + b;
  precise float bb = s - a;
  precise float e = (a - (s - bb)) + (b - bb);
  return vec2(s, e);
}

vec2 df_quick_two_sum(float a, float b) {  // |a| >= |b|
  precise float s = a + b;
  precise float e = b - (s - a);
  return vec2(s, e);
}

vec2 df_split(float a) {
  precise float t = 4097.0 * a;
  precise float hi = t - (t - a);
  precise float lo = a - hi;
  return vec2(hi, lo);
}

vec2 df_two_prod(float a, float b) {
  precise float p = a * b;
  vec2 as = df_split(a), bs = df_split(b);
  precise float e = ((as.x * bs.x - p) + as.x * bs.y + as.y * bs.x) + as.y * bs.y;
  return vec2(p, e);
}

vec2 df_add(vec2 a, vec2 b) {
  vec2 s = df_two_sum(a.x, b.x), t = df_two_sum(a.y, b.y);
  precise float e = s.y + t.x;
  vec2 u = df_quick_two_sum(s.x, e);
  precise float f = u.y + t.y;
  return df_quick_two_sum(u.x, f);
}

vec2 df_add_f(vec2 a, float b) {
  vec2 s = df_two_sum(a.x, b);
  precise float e = s.y + a.y;
  return df_quick_two_sum(s.x, e);
}

vec2 df_neg(vec2 a) { return -a; }

vec2 df_mul(vec2 a, vec2 b) {
  vec2 p = df_two_prod(a.x, b.x);
  precise float e = p.y + (a.x * b.y + a.y * b.x);
  return df_quick_two_sum(p.x, e);
}

vec2 df_mul_f(vec2 a, float b) {
  vec2 p = df_two_prod(a.x, b);
  precise float e = p.y + a.y * b;
  return df_quick_two_sum(p.x, e);
}

// An unsigned integer as an exact float-float (any 32-bit value).
vec2 df_from_uint(uint u) { return df_quick_two_sum(float(u >> 8) * 256.0, float(u & 255u)); }

#endif
