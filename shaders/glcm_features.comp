#version 450
// Haralick features of GLCMs (host/texture/glcm_vulkan.cpp; definitions and sources in
// host/texture/features.h). One workgroup per output matrix, reading the raw integer counts of
// glcm_count.comp: p(i,j) = sum over the matrix's offsets a of (c_a(i,j) [+ c_a(j,i)]) scale[a].
// The marginals px, py, p_{x+y}, p_{x-y} are summed exactly in integers per offset and scaled
// once (float sums of float probabilities cost cluster shade, a small third moment of a
// near-symmetric distribution, up to 3e-4 of relative accuracy on a 640 x 480 image). They go to
// shared memory; then three passes of per-invocation partial sums, each reduced in shared
// memory by a tree (any power-of-two workgroup size; no subgroup operations).
// Features that depend on i - j only (contrast, dissimilarity, homogeneity, idn, idmn) are
// summed over p_{x-y}; those on i + j (cluster shade, prominence) over p_{x+y}; HXY - HXY1 is
// minus the mutual information, summed directly as p log(p / (px py)).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

const uint MAX_LEVELS = 256;
const uint FEATURES = 21;  // kFeatureCount, enum order of features.h
const uint WG = gl_WorkGroupSize.x;

layout(std430, binding = 0) readonly buffer Counts { uint C[]; };     // [image][offset][L][L]
layout(std430, binding = 1) readonly buffer Scale { float scale[]; };  // per offset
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

shared float px[MAX_LEVELS], py[MAX_LEVELS], lpx[MAX_LEVELS], lpy[MAX_LEVELS];
shared float psum[2 * MAX_LEVELS], pdiff[MAX_LEVELS];
shared vec4 red0[WG], red1[WG], red2[WG], red3[WG];
shared uint nonzero_x, nonzero_y;

// Sums v0..v3 over the workgroup (v3.w is maximised instead); every invocation gets the result.
void reduce(uint t, inout vec4 v0, inout vec4 v1, inout vec4 v2, inout vec4 v3) {
  red0[t] = v0; red1[t] = v1; red2[t] = v2; red3[t] = v3;
  barrier();
  for (uint s = WG / 2; s > 0; s >>= 1) {
    if (t < s) {
      red0[t] += red0[t + s];
      red1[t] += red1[t + s];
      red2[t] += red2[t + s];
      vec4 a = red3[t], b = red3[t + s];
      red3[t] = vec4(a.xyz + b.xyz, max(a.w, b.w));
    }
    barrier();
  }
  v0 = red0[0]; v1 = red1[0]; v2 = red2[0]; v3 = red3[0];
  barrier();
}

float xlogx(float x) { return x > 0.0 ? x * log(x) : 0.0; }

// The offsets summed into output matrix m: [first, first + count) of the counts buffer.
uint first_counts, counts_in_matrix;

uint count_at(uint a, uint i, uint j) {
  uint base = (first_counts + a) * pc.levels * pc.levels;
  uint c = C[base + i * pc.levels + j];
  if (pc.symmetric != 0u) c += C[base + j * pc.levels + i];
  return c;
}

float scale_of(uint a) { return scale[(first_counts + a) % pc.offset_count]; }

float p_at(uint i, uint j) {
  float p = 0.0;
  for (uint a = 0; a < counts_in_matrix; ++a) p += float(count_at(a, i, j)) * scale_of(a);
  return p;
}

void main() {
  uint t = gl_LocalInvocationID.x, m = gl_WorkGroupID.x, L = pc.levels;
  first_counts = pc.average != 0u ? m * pc.offset_count : m;
  counts_in_matrix = pc.average != 0u ? pc.offset_count : 1u;
  float g0 = pc.first_level, fL = float(L);
  if (t == 0) { nonzero_x = 0; nonzero_y = 0; }
  barrier();

  // Marginals: exact integer sums per offset, scaled once.
  for (uint i = t; i < L; i += WG) {
    float sx = 0.0, sy = 0.0;
    for (uint a = 0; a < counts_in_matrix; ++a) {
      uint cx = 0, cy = 0;
      for (uint j = 0; j < L; ++j) {
        cx += count_at(a, i, j);
        cy += count_at(a, j, i);
      }
      sx += float(cx) * scale_of(a);
      sy += float(cy) * scale_of(a);
    }
    px[i] = sx; py[i] = sy;
    lpx[i] = sx > 0.0 ? log(sx) : 0.0;
    lpy[i] = sy > 0.0 ? log(sy) : 0.0;
    if (sx > 0.0) atomicAdd(nonzero_x, 1u);
    if (sy > 0.0) atomicAdd(nonzero_y, 1u);
  }
  for (uint k = t; k < 2 * L - 1; k += WG) {
    uint i0 = k < L ? 0 : k - L + 1, i1 = min(k, L - 1);
    float s = 0.0;
    for (uint a = 0; a < counts_in_matrix; ++a) {
      uint c = 0;
      for (uint i = i0; i <= i1; ++i) c += count_at(a, i, k - i);
      s += float(c) * scale_of(a);
    }
    psum[k] = s;
  }
  for (uint k = t; k < L; k += WG) {
    float s = 0.0;
    for (uint a = 0; a < counts_in_matrix; ++a) {
      uint c = 0;
      for (uint i = 0; i + k < L; ++i) {
        c += count_at(a, i, i + k);
        if (k > 0) c += count_at(a, i + k, i);
      }
      s += float(c) * scale_of(a);
    }
    pdiff[k] = s;
  }
  barrier();

  // Pass 1: means and entropies of the marginals, features of |i - j|.
  vec4 a0 = vec4(0), a1 = vec4(0), a2 = vec4(0), a3 = vec4(0);
  for (uint i = t; i < L; i += WG) {
    float fi = float(i), pd = pdiff[i];
    a0 += vec4((fi + g0) * px[i], (fi + g0) * py[i], -px[i] * lpx[i], -py[i] * lpy[i]);
    float hk = pc.homogeneity_squared != 0u ? fi * fi : fi;
    a1 += vec4(fi * pd, -xlogx(pd), fi * fi * pd, pd / (1.0 + hk));
    a2 += vec4(pd / (1.0 + fi / fL), pd / (1.0 + (fi * fi) / (fL * fL)), 0.0, 0.0);
  }
  for (uint k = t; k < 2 * L - 1; k += WG) {
    a3.xy += vec2((float(k) + 2.0 * g0) * psum[k], -xlogx(psum[k]));
  }
  reduce(t, a0, a1, a2, a3);
  float mux = a0.x, muy = a0.y, hx = a0.z, hy = a0.w;
  float diff_mean = a1.x, diff_ent = a1.y, contrast = a1.z, homog = a1.w;
  float idn = a2.x, idmn = a2.y, sum_avg = a3.x, sum_ent_ln = a3.y;

  // Pass 2: spreads about the means.
  float centre = pc.sum_variance_entropy != 0u ? sum_ent_ln * pc.inv_ln_base : sum_avg;
  vec4 b0 = vec4(0), b1 = vec4(0), b2 = vec4(0), b3 = vec4(0);
  for (uint i = t; i < L; i += WG) {
    float dx = float(i) + g0 - mux, dy = float(i) + g0 - muy, dd = float(i) - diff_mean;
    b0 += vec4(dx * dx * px[i], dy * dy * py[i], dd * dd * pdiff[i], 0.0);
  }
  for (uint k = t; k < 2 * L - 1; k += WG) {
    float ks = float(k) + 2.0 * g0, s = ks - mux - muy, c = ks - centre, q = psum[k];
    b1 += vec4(c * c * q, s * s * s * q, s * s * s * s * q, 0.0);
  }
  reduce(t, b0, b1, b2, b3);
  float varx = b0.x, vary = b0.y, diff_var = b0.z;
  float sum_var = b1.x, shade = b1.y, prom = b1.z;

  // Pass 3: the joint distribution itself.
  vec4 c0 = vec4(0), c1 = vec4(0), c2 = vec4(0), c3 = vec4(0);
  for (uint e = t; e < L * L; e += WG) {
    uint i = e / L, j = e - i * L;
    float v = p_at(i, j);
    if (v > 0.0) {
      float fa = float(i) + g0, fb = float(j) + g0, lv = log(v);
      c0 += vec4(fa * fb * v, v * v, -v * lv, (fa - mux) * (fb - muy) * v);
      c1.x += v * (lv - lpx[i] - lpy[j]);
      c3.w = max(c3.w, v);
    }
  }
  reduce(t, c0, c1, c2, c3);

  if (t == 0) {
    float autoc = c0.x, asm_ = c0.y, hxy = c0.z, cov = c0.w, mi = max(c1.x, 0.0), maxp = c3.w;
    float s = pc.inv_ln_base;
    bool constant = nonzero_x <= 1u || nonzero_y <= 1u;
    float denom = pc.correlation_variance != 0u ? varx * vary : sqrt(varx * vary);
    float hmax = max(hx, hy) * s;
    uint o = (pc.first_matrix + m) * FEATURES;
    F[o + 0] = autoc;
    F[o + 1] = contrast;
    F[o + 2] = constant ? pc.constant_correlation : cov / denom;
    F[o + 3] = prom;
    F[o + 4] = shade;
    F[o + 5] = diff_mean;  // dissimilarity = sum |i-j| p = mean of p_{x-y}
    F[o + 6] = pc.energy_root != 0u ? sqrt(asm_) : asm_;
    F[o + 7] = hxy * s;
    F[o + 8] = homog;
    F[o + 9] = maxp;
    F[o + 10] = varx;  // sum of squares about mux = variance of px
    F[o + 11] = sum_avg;
    F[o + 12] = sum_var;
    F[o + 13] = sum_ent_ln * s;
    F[o + 14] = diff_var;
    F[o + 15] = diff_ent * s;
    F[o + 16] = hmax > 0.0 ? -mi * s / hmax : 0.0;
    F[o + 17] = sqrt(max(0.0, 1.0 - exp(-2.0 * mi * s)));
    F[o + 18] = idn;
    F[o + 19] = idmn;
    F[o + 20] = asm_;
  }
}
