// SPDX-License-Identifier: Apache-2.0
// The heat-bath step shared by the gibbs_* shaders; host/mrf/gibbs_math.h is the same code in
// C++ (operation for operation, `precise` everywhere so nothing is contracted into an fma).
// Labels: 0 road, 1 rough, 2 obstacle, 3 unknown (cells without returns, never sampled).
#ifndef VKT_GIBBS_COMMON_GLSL
#define VKT_GIBBS_COMMON_GLSL
#include "rng.glsl"

const uint kUnknown = 3u;

// exp(x) for x <= 0, written out so that CPU and GPU agree to the bit (lavapipe's exp and
// glibc's expf differ in the last bit): y = x log2(e) = n + f, n = floor(y + 1/2), |f| <= 1/2;
// 2^f by a degree-4 near-minimax polynomial with p(0) = 1 and 2^n from its exponent bits;
// relative error < 1.1e-5 (every float in [-87, 0] checked), so a draw's probabilities move by
// at most that. Below -87: 0.
// (Taylor degree 6 after a two-part ln 2 reduction was 10 % slower for all 100 sweeps on llvmpipe.)
float exp_neg(float x) {
  bool underflow = x < uintBitsToFloat(0xc2ae0000u);
  x = max(x, uintBitsToFloat(0xc2ae0000u));  // branch-free: the result is masked below
  precise float y = x * uintBitsToFloat(0x3fb8aa3bu);
  precise float n = floor(y + 0.5);
  precise float f = y - n;
  precise float p = uintBitsToFloat(0x3c1e372eu);
  p = p * f + uintBitsToFloat(0x3d64b6afu);
  p = p * f + uintBitsToFloat(0x3e75fd9fu);
  p = p * f + uintBitsToFloat(0x3f317169u);
  p = p * f + 1.0;
  precise float scaled = p * intBitsToFloat((int(n) + 127) << 23);
  return underflow ? 0.0 : scaled;
}

// The energies of labels 0..2 of a cell, shared by the weights below. `packed` holds the
// neighbour counts per label, 8 bits each (label l at bits 8l); `degree` is the number of neighbours the cell has. Potts energy
// EN(l) = sum over neighbours of (-1 if equal, +1 if not) = degree - 2 n_l (000 Eq. 3);
// E(l) = EN(l) + alpha Ef(l) (Eq. 1); P(l) ~ exp(-(E(l) - Emin) / T); u in [0, 1).
vec3 gibbs_energies(uint packed, uint degree, vec4 ef, float alpha) {
  int d = int(degree);
  precise float e0 = float(d - 2 * int(packed & 255u)) + alpha * ef.x;
  precise float e1 = float(d - 2 * int((packed >> 8u) & 255u)) + alpha * ef.y;
  precise float e2 = float(d - 2 * int((packed >> 16u) & 255u)) + alpha * ef.z;
  return vec3(e0, e1, e2);
}

vec3 gibbs_weights(uint packed, uint degree, vec4 ef, float alpha, float inv_t) {
  vec3 e = gibbs_energies(packed, degree, ef, alpha);
  float e0 = e.x, e1 = e.y, e2 = e.z;
  float emin = min(e0, min(e1, e2));
  precise float w0 = exp_neg((emin - e0) * inv_t);
  precise float w1 = exp_neg((emin - e1) * inv_t);
  precise float w2 = exp_neg((emin - e2) * inv_t);
  return vec3(w0, w1, w2);
}

// The same weights with two exp_neg calls instead of three (for shaders where every line runs
// for every invocation, as on llvmpipe): the weight of the first least-energy label is
// exp_neg(0 * inv_t) = exp_neg(0) = 1.0 exactly (n = 0, r = 0, p = 1), so it is set to 1.0 and
// only the other two are computed, by the same operations: bit-identical to gibbs_weights.
vec3 gibbs_weights_two_exp(uint packed, uint degree, vec4 ef, float alpha, float inv_t) {
  vec3 e = gibbs_energies(packed, degree, ef, alpha);
  float e0 = e.x, e1 = e.y, e2 = e.z;
  float emin = min(e0, min(e1, e2));
  bool m0 = e0 == emin, m1 = !m0 && e1 == emin, m2 = !m0 && !m1;
  float a = m0 ? e1 : e0, b = m2 ? e1 : e2;  // the labels other than the minimum, in order
  precise float wa = exp_neg((emin - a) * inv_t);
  precise float wb = exp_neg((emin - b) * inv_t);
  return vec3(m0 ? 1.0 : wa, m0 ? wa : (m1 ? 1.0 : wb), m2 ? 1.0 : wb);
}

// The draw from the weights. When only one weight is non-zero the result does not depend on
// u (t = u w < w for the first non-zero w ... and 0 < 0 fails for the zero ones), so callers
// may skip the random draw then and pass any u.
uint gibbs_pick(vec3 w, float u) {
  precise float c01 = w.x + w.y;
  precise float total = c01 + w.z;
  precise float t = u * total;
  return t < w.x ? 0u : (t < c01 ? 1u : 2u);
}

uint gibbs_choose(uint packed, uint degree, vec4 ef, float alpha, float inv_t, float u) {
  return gibbs_pick(gibbs_weights(packed, degree, ef, alpha, inv_t), u);
}

#ifdef VKT_GIBBS_NEIGHBOURS
// The including shader defines `uint neighbour_label(uint index)` (its label buffer).
uint neighbour_label(uint index);

// Counts per label of the cell's existing neighbours (8 or 4), packed 8 bits per label, and
// the number of neighbours (border cells have fewer: they use the neighbours they have).
uint count_neighbours(int x, int y, int rows, int cols, bool eight, out uint degree) {
  uint packed = 0u;
  degree = 0u;
  for (int dy = -1; dy <= 1; ++dy) {
    int ny = y + dy;
    if (ny < 0 || ny >= rows) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      if ((dx == 0 && dy == 0) || (!eight && dx != 0 && dy != 0)) continue;
      int nx = x + dx;
      if (nx < 0 || nx >= cols) continue;
      packed += 1u << (8u * neighbour_label(uint(ny * cols + nx)));
      degree += 1u;
    }
  }
  return packed;
}
#endif

#endif
