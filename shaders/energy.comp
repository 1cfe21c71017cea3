// SPDX-License-Identifier: Apache-2.0
#version 450
// Feature energy Ef[cell][class] (000 Eq. 4), once per scan, and the initial labels (the
// per-cell maximum-likelihood class). Ef(c) = sum_k (f_k - mu_ck)^2 * inv_two_var_ck
// + sum_k log_ck, where inv_two_var = 1 / (2 sigma^2) and log_ck = log(sqrt(2 pi) sigma_ck)
// are computed once on the host (host/mrf/energy.cpp, same order of operations); a term whose
// min_count exceeds the cell's point count is left out (both parts); a one-sided term adds
// nothing when the feature is above the mean (the obstacle class). A class with several mixture
// components takes the least (component energy + its -log weight); then the class offset. A cell is
// empty when its point count (feature 0) is not > 0: Ef = 0 and label unknown (3). The obstacle
// lock (EnergyModel::obstacle_lock) then raises the drivable energies of a cell whose obstacle
// energy is below both by more than the margin. A term whose
// feature is not finite (remission of a scan without it) is left out too, both parts. Ef is clamped to 1e30 so that no inf reaches the sweeps.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

struct Term {
  uint feature;      // index into the feature vector (bits 0-14), one-sided (bit 15), min_count (16-31)
  float mean;
  float inv_two_var;
  float log_term;    // log(sqrt(2 pi) sigma)
};

layout(std430, binding = 0) readonly buffer Features { float features[]; };
layout(std430, binding = 1) readonly buffer Terms { Term terms[]; };  // 3 classes x terms_per_class, bands
layout(std430, binding = 2) writeonly buffer Energy { vec4 ef[]; };
layout(std430, binding = 3) writeonly buffer Labels { uint labels[]; };
// Two class models (the temporal classifier): a cell is scored only when cell_select is all
// (0xffffffff) or its entry equals cell_select; a second dispatch with the other model and
// select writes the rest (host/mrf/energy.h FeatureEnergyPass::record).
layout(std430, binding = 4) readonly buffer CellModel { uint cell_model[]; };
layout(push_constant) uniform Push {
  uint cells, stride, terms_per_class, bands;
  float offset0, offset1, offset2;  // per class, added after the terms (EnergyModel::offset)
  float obstacle_lock;              // EnergyModel::obstacle_lock (+inf: off)
  float weight0, weight1, weight2;  // per class, -log weight of its first component
  uint cell_select;                  // 0xffffffff: every cell; else only cells of that model
  float from0, from1, from2, pad4;        // per class, the count band of its first component
  float to0, to1, to2, pad5;
} pc;

// One class's term k added to its two running sums (same operations, same order as the C++
// class_feature_energy). The three classes share one loop over k, so each feature value is
// loaded once per cell (the terms are at uniform indices: one scalar load each on llvmpipe).
void add_term(uint index, float count, float f, inout float e, inout float logs) {
  Term t = terms[index];
  if (count < float(t.feature >> 16)) return;  // the minimum-count rule
  if (isnan(f) || isinf(f)) return;            // a feature the cell lacks: marginalised too
  precise float nl = logs + t.log_term;
  logs = nl;
  precise float d = f - t.mean;
  if ((t.feature & 0x8000u) != 0u && d > 0.0) d = 0.0;  // one-sided: only below the mean
  precise float term = d * d * t.inv_two_var;
  precise float ne = e + term;
  e = ne;
}

float component_energy(float e, float logs, float weight) {
  precise float total = e + logs;
  precise float weighted = total + weight;
  return weighted;
}

// kObstacleLockEnergy (host/mrf/energy.h) added to a locked cell's drivable energy, clamped.
float locked(float e) {
  precise float raised = e + 1000.0;
  return min(raised, uintBitsToFloat(0x7149f2cau));
}

float finish_energy(float best, float offset) {
  precise float shifted = best + offset;
  return min(shifted, uintBitsToFloat(0x7149f2cau));  // 1e30f
}

void main() {
  uint cell = gl_GlobalInvocationID.x;
  if (cell >= pc.cells) return;
  if (pc.cell_select != 0xffffffffu && cell_model[cell] != pc.cell_select) return;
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
  const float inf = uintBitsToFloat(0x7f800000u);
  float b0 = count >= pc.from0 && count < pc.to0 ? component_energy(s0, l0, pc.weight0) : inf;
  float b1 = count >= pc.from1 && count < pc.to1 ? component_energy(s1, l1, pc.weight1) : inf;
  float b2 = count >= pc.from2 && count < pc.to2 ? component_energy(s2, l2, pc.weight2) : inf;
  // Further mixture components, grouped by count band on the host (energy.cpp band_intervals):
  // a table of pc.bands disjoint intervals (first term index, lo, hi, end term index), then each
  // interval's components (a header term: class, weight energy; then n terms) in model order.
  // A cell's count lies in at most one interval, whose components are exactly those the C++
  // class_feature_energy takes, in its order, so the min sees the same sequence. Each lane
  // loops over its own band only: a subgroup pays for its largest band, not for every
  // component of every band its cells are in (the table scan is uniform).
  uint table = 3u * n, first = 0u, end = 0u;
  for (uint j = 0u; j < pc.bands; ++j) {
    Term band = terms[table + j];
    if (count >= band.mean && count < band.inv_two_var) {
      first = band.feature;
      end = floatBitsToUint(band.log_term);
    }
  }
  for (uint head = first; head < end; head += n + 1u) {
    uint c = terms[head].feature;
    float w = terms[head].mean;
    precise float s = 0.0, l = 0.0;
    for (uint k = 0u; k < n; ++k) {
      float f = features[base + (terms[head + 1u + k].feature & 0x7fffu)];
      add_term(head + 1u + k, count, f, s, l);
    }
    float e = component_energy(s, l, w);
    if (c == 0u) b0 = min(b0, e);
    else if (c == 1u) b1 = min(b1, e);
    else b2 = min(b2, e);
  }
  float e0 = finish_energy(b0, pc.offset0);
  float e1 = finish_energy(b1, pc.offset1);
  float e2 = finish_energy(b2, pc.offset2);
  // The obstacle lock: strong obstacle evidence outweighs any Potts term (energy.h).
  precise float margin = e2 + pc.obstacle_lock;
  if (margin < min(e0, e1)) {
    e0 = locked(e0);
    e1 = locked(e1);
  }
  ef[cell] = vec4(e0, e1, e2, 0.0);
  labels[cell] = e0 <= e1 && e0 <= e2 ? 0u : (e1 <= e2 ? 1u : 2u);
}
