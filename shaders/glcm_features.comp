// SPDX-License-Identifier: Apache-2.0
#version 450
// Haralick features of GLCMs (host/texture/glcm_vulkan.cpp; definitions and sources in
// host/texture/features.h). One workgroup per output matrix, reading the raw integer counts c_a
// of its offsets a: p(i,j) = sum_a (c_a(i,j) [+ c_a(j,i)]) scale[a].
//
// 1. Count sweep: invocation t owns row t and column t (-> px, py), the anti-diagonals i+j = t
//    and L+t (-> p_{x+y}) and the diagonals j-i = t and t-L (-> p_{x-y}); cell (q, (t-q) mod L)
//    and (q, (q+t) mod L) at step q, so every lane runs L steps and sums exactly in integers.
//    The sums are scaled once into float-float (glcm_df.glsl) shared arrays.
// 2. Cell sweep (row t; half of it for symmetric matrices): entropy, ASM, maximum and the mutual
//    information as sum q g(p/q - 1), q = px py (kl_g below, no cancellation),
//    plus the first moments and entropies of the marginals.
// 3. Central moments of the marginals about the float-float means.
// Everything that is a polynomial in i, j comes from the marginals: sum i j p =
// (E[(i+j)^2] - E[(i-j)^2]) / 4 and cov = (Var(i+j) - Var(i-j)) / 4, Var(i-j) = contrast -
// (mux - muy)^2 (exact identities). Means, spreads, cluster shade / prominence and covariance are
// float-float sums: cluster shade, a small third moment of a near-symmetric distribution, lost
// ~5e-5 of relative accuracy to float cancellation when summed in float. Reductions: a
// subgroup butterfly (subgroupShuffleXor) per subgroup, then one invocation over the subgroups.
// Loops: at most ~3 L x (offsets per matrix) iterations per invocation (lavapipe's 65,535 loop
// limit; the host checks it).
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#include "common.glsl"
#include "glcm_df.glsl"

const uint MAX_LEVELS = 256;
const uint FEATURES = 21;  // kFeatureCount, enum order of features.h
const uint WG = gl_WorkGroupSize.x;  // a power of two >= levels
const uint MAX_SUBGROUPS = 64;
const uint SLOTS = 8;  // vec4 slots per reduction (two float-floats each)

layout(std430, binding = 0) readonly buffer Counts { uint C[]; };     // [image][offset][L][L]
layout(std430, binding = 1) readonly buffer Scale { vec2 scale[]; };   // per offset, float-float
layout(std430, binding = 2) buffer Features { float F[]; };            // [matrix][FEATURES]
layout(push_constant) uniform Push {
  uint levels;
  uint offset_count;
  uint symmetric;
  uint average;               // 1: one matrix per image, the mean over its offsets
  uint first_matrix;          // output row of this dispatch's first matrix
  float first_level;          // g0: 1 (paper) or 0 (skimage)
  uint homogeneity_squared;   // 0: 1/(1+|i-j|), 1: 1/(1+(i-j)^2)
  uint energy_root;           // 0: ASM, 1: sqrt(ASM)
  uint correlation_variance;  // 0: cov/(sx sy), 1: cov/(sx^2 sy^2)
  uint sum_variance_entropy;  // 0: about the sum average, 1: about the sum entropy (Haralick's typo)
  float constant_correlation; // correlation when a marginal is constant
  float inv_ln_base;          // 1 / ln(log base)
} pc;

shared vec2 px[MAX_LEVELS], py[MAX_LEVELS], pdiff[MAX_LEVELS], pdiff_neg[MAX_LEVELS];
shared vec2 psum[2 * MAX_LEVELS];
shared vec4 red[SLOTS][MAX_SUBGROUPS];
shared vec4 total[SLOTS];
shared uint nonzero_x, nonzero_y, max_bits;

// Sums the float-floats v[k].xy and v[k].zw over the workgroup; every invocation gets the sums.
void reduce(inout vec4 v[SLOTS], uint slots) {
  uint width = min(gl_SubgroupSize, WG);
  for (uint k = 0; k < slots; ++k) {
    vec4 a = v[k];
    for (uint o = 1; o < width; o <<= 1) {
      vec4 b = subgroupShuffleXor(a, o);
      a = vec4(df_add(a.xy, b.xy), df_add(a.zw, b.zw));
    }
    v[k] = a;
  }
  if (gl_SubgroupInvocationID == 0)
    for (uint k = 0; k < slots; ++k) red[k][gl_SubgroupID] = v[k];
  barrier();
  if (gl_LocalInvocationID.x == 0) {
    uint groups = (WG + width - 1) / width;
    for (uint k = 0; k < slots; ++k) {
      vec4 a = red[k][0];
      for (uint g = 1; g < groups; ++g) a = vec4(df_add(a.xy, red[k][g].xy), df_add(a.zw, red[k][g].zw));
      total[k] = a;
    }
  }
  barrier();
  for (uint k = 0; k < slots; ++k) v[k] = total[k];
  barrier();
}

float xlogx(float x) { return x > 0.0 ? x * log(x) : 0.0; }

// g(d) = (1 + d) log(1 + d) - d >= 0, d = p / q - 1: the mutual information is
// sum q g(p / q - 1) over all cells, q = px py (= sum p log(p / q), as sum (p - q) = 0), a sum of
// non-negative terms even where p ~ q (near-independent images, where sum p log(p / q) and
// HX + HY - HXY cancel). Small |d|: g = 2 z^2 (1 + z/3 + z^2/3 + z^3/5 + z^4/5 + ...) / (1 - z),
// z = d / (2 + d) (from log(1 + d) = 2 atanh z), truncated after z^18 (|z| < 0.3: < 1e-9).
float kl_g(float d) {
  if (d <= -1.0) return 1.0;  // p = 0
  float z = d / (2.0 + d);
  if (abs(z) < 0.3) {
    // Horner on c_k = 1 / (2 ceil(k / 2) + 1), k = 16 .. 0 (unrolled: no loop iterations).
    float s = 1.0 / 17.0;
    s = s * z + 1.0 / 17.0;
    s = s * z + 1.0 / 15.0;
    s = s * z + 1.0 / 15.0;
    s = s * z + 1.0 / 13.0;
    s = s * z + 1.0 / 13.0;
    s = s * z + 1.0 / 11.0;
    s = s * z + 1.0 / 11.0;
    s = s * z + 1.0 / 9.0;
    s = s * z + 1.0 / 9.0;
    s = s * z + 1.0 / 7.0;
    s = s * z + 1.0 / 7.0;
    s = s * z + 1.0 / 5.0;
    s = s * z + 1.0 / 5.0;
    s = s * z + 1.0 / 3.0;
    s = s * z + 1.0 / 3.0;
    s = s * z + 1.0;
    return 2.0 * z * z * s / (1.0 - z);
  }
  return (1.0 + d) * log(1.0 + d) - d;
}

// 1 - exp(-x) for x >= 0 without cancellation at small x (imc2 of near-independent images).
float one_minus_exp_neg(float x) {
  if (x >= 0.25) return 1.0 - exp(-x);
  float s = 1.0;
  for (int k = 10; k >= 1; --k) s = 1.0 - s * x / float(k + 1);
  return x * s;
}

void main() {
  const uint t = gl_LocalInvocationID.x, m = gl_WorkGroupID.x, L = pc.levels;
  const uint first = pc.average != 0u ? m * pc.offset_count : m;
  const uint offsets = pc.average != 0u ? pc.offset_count : 1u;
  const bool sym = pc.symmetric != 0u;
  const float g0 = pc.first_level, fL = float(L);
  if (t == 0) { nonzero_x = 0; nonzero_y = 0; max_bits = 0; }

  // 1. Count sweep. Lane t writes only its own slots (pdiff_neg[L - t] included).
  if (t < L) {
    vec2 sx = vec2(0), sy = vec2(0), s1 = vec2(0), s2 = vec2(0), dp = vec2(0), dn = vec2(0);
    for (uint a = 0; a < offsets; ++a) {
      const uint base = (first + a) * L * L;
      uint row = 0, col = 0, anti1 = 0, anti2 = 0, diag_p = 0, diag_n = 0;
      for (uint q = 0; q < L; ++q) {
        row += C[base + t * L + q];
        col += C[base + q * L + t];
        bool wrap_a = q > t, wrap_d = q + t >= L;
        uint ja = wrap_a ? L + t - q : t - q, jd = wrap_d ? q + t - L : q + t;
        uint ca = C[base + q * L + ja], cd = C[base + q * L + jd];
        anti1 += wrap_a ? 0u : ca;
        anti2 += wrap_a ? ca : 0u;
        diag_p += wrap_d ? 0u : cd;
        diag_n += wrap_d ? cd : 0u;
      }
      vec2 s = scale[(first + a) % pc.offset_count];
      vec2 r = df_from_uint(row), c = df_from_uint(col);
      if (sym) { r = df_add(r, c); c = r; }
      float f = sym ? 2.0 : 1.0;  // p + p^T doubles the sums over i+j and |i-j|
      sx = df_add(sx, df_mul(r, s));
      sy = df_add(sy, df_mul(c, s));
      s1 = df_add(s1, df_mul(df_from_uint(anti1), s) * f);
      s2 = df_add(s2, df_mul(df_from_uint(anti2), s) * f);
      dp = df_add(dp, df_mul(df_from_uint(diag_p), s) * f);
      dn = df_add(dn, df_mul(df_from_uint(diag_n), s) * f);
    }
    px[t] = sx;
    py[t] = sy;
    psum[t] = s1;
    if (t + 1 < L) psum[L + t] = s2;
    pdiff[t] = dp;
    if (t > 0) pdiff_neg[L - t] = dn;
    else pdiff_neg[0] = vec2(0);
  }
  barrier();
  if (t < L) {
    pdiff[t] = df_add(pdiff[t], pdiff_neg[t]);
    if (px[t].x > 0.0) atomicAdd(nonzero_x, 1u);
    if (py[t].x > 0.0) atomicAdd(nonzero_y, 1u);
  }
  barrier();

  // 2. Cell sweep over row t, and the first moments / entropies of the marginals.
  vec4 v[SLOTS];
  for (uint k = 0; k < SLOTS; ++k) v[k] = vec4(0);
  // v0 (mux, muy) v1 (hx, hy) v2 (contrast, dissimilarity) v3 (difference entropy, sum average)
  // v4 (sum entropy, E[(i+j)^2]) v5 (ASM, HXY) v6 (mutual information, homogeneity) v7 (idn, idmn)
  if (t < L) {
    float fi = float(t) + g0;
    vec2 pxi = px[t], pyi = py[t], pd = pdiff[t];
    v[0] = vec4(df_mul_f(pxi, fi), df_mul_f(pyi, fi));
    v[1] = vec4(-xlogx(pxi.x), 0.0, -xlogx(pyi.x), 0.0);
    float k = float(t), hk = pc.homogeneity_squared != 0u ? k * k : k;
    v[2] = vec4(df_mul_f(pd, k * k), df_mul_f(pd, k));
    v[3].xy = vec2(-xlogx(pd.x), 0.0);
    v[6].zw = vec2(pd.x / (1.0 + hk), 0.0);
    v[7] = vec4(pd.x / (1.0 + k / fL), 0.0, pd.x / (1.0 + (k * k) / (fL * fL)), 0.0);
    for (uint kk = t; kk < 2 * L - 1; kk += L) {
      float ks = float(kk) + 2.0 * g0;
      vec2 ps = psum[kk];
      v[3].zw = df_add(v[3].zw, df_mul_f(ps, ks));
      v[4].xy = df_add_f(v[4].xy, -xlogx(ps.x));
      v[4].zw = df_add(v[4].zw, df_mul_f(ps, ks * ks));
    }

    // Symmetric matrices: only cells (t, (t + q) mod L) with q <= L / 2, each standing for
    // (i, j) and (j, i) (weight 2; the pairs q = L / 2 of even L are reached from both ends: counted by lanes < L / 2).
    float maxv = 0.0;
    vec2 asm_ = vec2(0), hxy = vec2(0), mi = vec2(0);
    const uint steps = sym ? L / 2u + 1u : L;
    for (uint q = 0; q < steps; ++q) {
      uint j = sym ? (t + q >= L ? t + q - L : t + q) : q;
      vec2 pp = vec2(0);  // float-float p(t, j)
      for (uint a = 0; a < offsets; ++a) {
        const uint base = (first + a) * L * L;
        uint c = C[base + t * L + j];
        if (sym) c += C[base + j * L + t];
        pp = df_add(pp, df_mul(df_from_uint(c), scale[pc.average != 0u ? a : m % pc.offset_count]));
      }
      float p = pp.x, w = sym && q > 0u ? 2.0 : 1.0;
      bool counted = !(sym && (L & 1u) == 0u && q == L / 2u && t >= L / 2u);
      vec2 qq = df_mul(pxi, py[j]);
      if (counted && qq.x > 0.0) mi = df_add_f(mi, w * qq.x * kl_g(df_add(pp, -qq).x / qq.x));
      if (p > 0.0 && counted) {
        float lp = log(p);
        asm_ = df_add_f(asm_, w * p * p);
        hxy = df_add_f(hxy, -w * p * lp);
        maxv = max(maxv, p);
      }
    }
    v[5] = vec4(asm_, hxy);
    v[6].xy = mi;
    atomicMax(max_bits, floatBitsToUint(maxv));  // p >= 0: the bits order as the floats
  }
  reduce(v, SLOTS);
  vec2 mux = v[0].xy, muy = v[0].zw, hx = v[1].xy, hy = v[1].zw;
  vec2 contrast = v[2].xy, diff_mean = v[2].zw, sum_avg = v[3].zw, es2 = v[4].zw;
  float diff_ent = v[3].x, sum_ent_ln = v[4].x, asm_ = v[5].x, hxy = v[5].z;
  float mi = max(v[6].x, 0.0), homog = v[6].z, idn = v[7].x, idmn = v[7].z;

  // 3. Central moments about the float-float means.
  vec4 w[SLOTS];
  for (uint k = 0; k < SLOTS; ++k) w[k] = vec4(0);
  // w0 (varx, vary) w1 (difference variance, sum variance) w2 (shade, prominence) w3 (Var(i+j), -)
  vec2 mus = df_add(mux, muy);
  vec2 centre = pc.sum_variance_entropy != 0u ? vec2(sum_ent_ln * pc.inv_ln_base, 0.0) : sum_avg;
  if (t < L) {
    float fi = float(t) + g0;
    vec2 dx = df_add_f(-mux, fi), dy = df_add_f(-muy, fi), dd = df_add_f(-diff_mean, float(t));
    w[0] = vec4(df_mul(df_mul(dx, dx), px[t]), df_mul(df_mul(dy, dy), py[t]));
    w[1].xy = df_mul(df_mul(dd, dd), pdiff[t]);
    for (uint kk = t; kk < 2 * L - 1; kk += L) {
      float ks = float(kk) + 2.0 * g0;
      vec2 ps = psum[kk], c = df_add_f(-centre, ks), s = df_add_f(-mus, ks);
      vec2 s2 = df_mul(s, s), s2p = df_mul(s2, ps), s3p = df_mul(s2p, s);
      w[1].zw = df_add(w[1].zw, df_mul(df_mul(c, c), ps));
      w[2].xy = df_add(w[2].xy, s3p);
      w[2].zw = df_add(w[2].zw, df_mul(s3p, s));
      w[3].xy = df_add(w[3].xy, s2p);
    }
  }
  reduce(w, 4);

  if (t == 0) {
    vec2 varx = w[0].xy, vary = w[0].zw, dmu = df_add(mux, -muy);
    // cov = (Var(i+j) - contrast + (mux - muy)^2) / 4; sum i j p = (E[(i+j)^2] - contrast) / 4
    vec2 cov4 = df_add(df_add(w[3].xy, -contrast), df_mul(dmu, dmu));
    float cov = 0.25 * cov4.x, autoc = 0.25 * df_add(es2, -contrast).x;
    float s = pc.inv_ln_base;
    bool constant = nonzero_x <= 1u || nonzero_y <= 1u;
    float denom = pc.correlation_variance != 0u ? varx.x * vary.x : sqrt(varx.x * vary.x);
    float hmax = max(hx.x, hy.x) * s;
    uint o = (pc.first_matrix + m) * FEATURES;
    F[o + 0] = autoc;
    F[o + 1] = contrast.x;
    F[o + 2] = constant ? pc.constant_correlation : cov / denom;
    F[o + 3] = w[2].z;
    F[o + 4] = w[2].x;
    F[o + 5] = diff_mean.x;  // dissimilarity = sum |i-j| p = mean of p_{x-y}
    F[o + 6] = pc.energy_root != 0u ? sqrt(asm_) : asm_;
    F[o + 7] = hxy * s;
    F[o + 8] = homog;
    F[o + 9] = uintBitsToFloat(max_bits);
    F[o + 10] = varx.x;  // sum of squares about mux = variance of px
    F[o + 11] = sum_avg.x;
    F[o + 12] = w[1].z;
    F[o + 13] = sum_ent_ln * s;
    F[o + 14] = w[1].x;
    F[o + 15] = diff_ent * s;
    F[o + 16] = hmax > 0.0 ? -mi * s / hmax : 0.0;
    F[o + 17] = sqrt(one_minus_exp_neg(2.0 * mi * s));
    F[o + 18] = idn;
    F[o + 19] = idmn;
    F[o + 20] = asm_;
  }
}
