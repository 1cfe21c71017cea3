#version 450
// Feature energy Ef[cell][class] (000 Eq. 4), once per scan, and the initial labels (the
// per-cell maximum-likelihood class). Ef(c) = sum_k (f_k - mu_ck)^2 * inv_two_var_ck
// + sum_k log_ck, where inv_two_var = 1 / (2 sigma^2) and log_ck = log(sqrt(2 pi) sigma_ck)
// are computed once on the host (host/mrf/energy.cpp, same order of operations); a term whose
// min_count exceeds the cell's point count is left out (both parts); a one-sided term adds
// nothing when the feature is above the mean (the obstacle class). A cell is
// empty when its point count (feature 0) is not > 0: Ef = 0 and label unknown (3). A feature
// that is not finite adds nothing. Ef is clamped to 1e30 so that no inf reaches the sweeps.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

struct Term {
  uint feature;      // index into the feature vector (bits 0-14), one-sided (bit 15), min_count (16-31)
  float mean;
  float inv_two_var;
  float log_term;    // log(sqrt(2 pi) sigma)
};

layout(std430, binding = 0) readonly buffer Features { float features[]; };
layout(std430, binding = 1) readonly buffer Terms { Term terms[]; };  // 3 classes x terms_per_class
layout(std430, binding = 2) writeonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 3) writeonly buffer Labels { uint labels[]; };
layout(push_constant) uniform Push {
  uint cells, stride, terms_per_class, pad;
  float log_sum0, log_sum1, log_sum2, pad2;
} pc;

// One class's term k added to its two running sums (same operations, same order as the C++
// class_feature_energy). The three classes share one loop over k, so each feature value is
// loaded once per cell (the terms are at uniform indices: one scalar load each on llvmpipe).
void add_term(uint index, float count, float f, inout float e, inout float logs) {
  Term t = terms[index];
  if (count < float(t.feature >> 16)) return;  // the minimum-count rule
  precise float nl = logs + t.log_term;
  logs = nl;
  if (isnan(f) || isinf(f)) return;
  precise float d = f - t.mean;
  if ((t.feature & 0x8000u) != 0u && d > 0.0) d = 0.0;  // one-sided: only below the mean
  precise float term = d * d * t.inv_two_var;
  precise float ne = e + term;
  e = ne;
}

float finish_energy(float e, float logs) {
  precise float total = e + logs;
  return min(total, uintBitsToFloat(0x7149f2cau));  // 1e30f
}

void main() {
  uint cell = gl_GlobalInvocationID.x;
  if (cell >= pc.cells) return;
  uint base = cell * pc.stride;
  if (!(features[base] > 0.0)) {
    ef[cell] = vec4(0.0);
    labels[cell] = 3u;
    return;
  }
  // The feature index of term k is the same for every class (one model feature list).
  float count = features[base];
  precise float s0 = 0.0, s1 = 0.0, s2 = 0.0, l0 = 0.0, l1 = 0.0, l2 = 0.0;
  uint n = pc.terms_per_class;  // (a specialization constant, unrolled, was 2-3x slower on llvmpipe)
  for (uint k = 0u; k < n; ++k) {
    float f = features[base + (terms[k].feature & 0x7fffu)];
    add_term(k, count, f, s0, l0);
    add_term(n + k, count, f, s1, l1);
    add_term(2u * n + k, count, f, s2, l2);
  }
  float e0 = finish_energy(s0, l0);
  float e1 = finish_energy(s1, l1);
  float e2 = finish_energy(s2, l2);
  ef[cell] = vec4(e0, e1, e2, 0.0);
  labels[cell] = e0 <= e1 && e0 <= e2 ? 0u : (e1 <= e2 ? 1u : 2u);
}
