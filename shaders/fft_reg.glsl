// SPDX-License-Identifier: Apache-2.0
// Register-resident complex FFT of M = 2^LOG2M values for one invocation (spectrum_fft_r2c_reg.comp,
// spectrum_psd_reg.comp): for CPU Vulkan drivers (lavapipe), where invocations are SIMD lanes and every
// buffer, shared or private-array access with a computed index costs a loop over the lanes.
// Every loop has a trip count fixed by the specialization constant LOG2M (declared by the
// includer) and is unrolled, so the values live in SSA registers (LLVM spills them as whole
// vectors), every twiddle is a constant folded at pipeline creation, and only the includer's
// loads and stores touch memory. Radix-4 decimation in frequency in place (one radix-2 stage
// when LOG2M is odd); the digit reversal is folded into constant indices (fft_reg_output).
#ifndef VKT_FFT_REG_GLSL
#define VKT_FFT_REG_GLSL
#extension GL_EXT_control_flow_attributes : require

const uint M = 1u << LOG2M;
const uint STAGES4 = LOG2M / 2u;        // radix-4 stages (LOG2M <= 9: at most 4)
const bool ODD = (LOG2M & 1u) == 1u;    // then one radix-2 stage last
const float TWO_PI = 6.28318530717958647692;

vec2 a[M];

vec2 cmul(vec2 u, vec2 v) { return vec2(u.x * v.x - u.y * v.y, u.x * v.y + u.y * v.x); }
vec2 minus_i(vec2 u) { return vec2(u.y, -u.x); }

// exp(-2 pi i j / n) for a power-of-two n; j, n are constants after unrolling, so this folds.
// Reduced to an angle of at most pi/4 (exact in float) before cos/sin, for accuracy.
vec2 expi(uint j, uint n) {
  float x = float(j % n) / float(n);  // exact: n is a power of two
  float sign = 1.0;
  if (x >= 0.5) { x -= 0.5; sign = -1.0; }
  bool quarter = x >= 0.25;
  if (quarter) x -= 0.25;
  vec2 w;
  if (x > 0.125) {
    float t = TWO_PI * (0.25 - x);
    w = vec2(sin(t), -cos(t));
  } else {
    float t = TWO_PI * x;
    w = vec2(cos(t), -sin(t));
  }
  if (quarter) w = minus_i(w);
  return sign * w;
}

// Position of frequency f in the in-place DIF output (digits reversed: radix 4, then 2).
uint fft_reg_position(uint f) {
  uint p = 0u, span = M, rest = f;
  [[unroll]] for (uint s = 0u; s < STAGES4; ++s) {
    span /= 4u;
    p += (rest & 3u) * span;
    rest >>= 2u;
  }
  if (ODD) p += rest & 1u;
  return p;
}

// Radix-4 DIF stage s: groups of span = M / 4^s, butterflies j < q = span / 4 in each group.
void fft_reg_stage(uint s) {
  uint span = M >> (2u * s), q = span / 4u;
  [[unroll]] for (uint t = 0u; t < M / 4u; ++t) {
    uint j = t % q, b = (t / q) * span;
    vec2 x0 = a[b + j], x1 = a[b + j + q], x2 = a[b + j + 2u * q], x3 = a[b + j + 3u * q];
    vec2 t0 = x0 + x2, t1 = x0 - x2, t2 = x1 + x3, t3 = minus_i(x1 - x3);
    a[b + j] = t0 + t2;
    if (j == 0u) {
      a[b + j + q] = t1 + t3;
      a[b + j + 2u * q] = t0 - t2;
      a[b + j + 3u * q] = t1 - t3;
    } else {
      a[b + j + q] = cmul(t1 + t3, expi(j, span));
      a[b + j + 2u * q] = cmul(t0 - t2, expi(2u * j, span));
      a[b + j + 3u * q] = cmul(t1 - t3, expi(3u * j, span));
    }
  }
}

// The complex FFT of a[] in place (output digit-reversed).
void fft_reg_forward() {
  // Stages as separate calls with constant arguments: every loop then has a constant trip
  // count without nesting in another loop, which is what NIR unrolls.
  if (STAGES4 > 0u) fft_reg_stage(0u);
  if (STAGES4 > 1u) fft_reg_stage(1u);
  if (STAGES4 > 2u) fft_reg_stage(2u);
  if (STAGES4 > 3u) fft_reg_stage(3u);
  if (ODD) {
    [[unroll]] for (uint b = 0u; b < M; b += 2u) {
      vec2 x0 = a[b], x1 = a[b + 1u];
      a[b] = x0 + x1;
      a[b + 1u] = x0 - x1;
    }
  }
}

// Bin k (0..M) of the real FFT of length 2M whose samples were packed as a[n] = (x[2n], x[2n+1])
// before fft_reg_forward(): the post-twiddle of spectrum_fft_r2c.comp. k must be a constant.
vec2 fft_reg_output(uint k) {
  vec2 zk = a[fft_reg_position(k & (M - 1u))];
  vec2 zc = a[fft_reg_position((M - k) & (M - 1u))];
  zc.y = -zc.y;
  vec2 e = 0.5 * (zk + zc);
  vec2 o = minus_i(0.5 * (zk - zc));
  return e + cmul(expi(k, 2u * M), o);
}
#endif
