// SPDX-License-Identifier: Apache-2.0
// The heat-bath step of the Gibbs sweeps, the C++ twin of shaders/gibbs_common.glsl: the same
// operations in the same order (the project compiles with -ffp-contract=off, the shader marks
// them `precise`), so CPU and GPU pick the same label for the same draw.
#pragma once
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>

namespace vkt::mrf {

constexpr uint8_t kRoadLabel = 0, kRoughLabel = 1, kObstacleLabel = 2, kUnknownLabel = 3;

inline float f32(uint32_t bits) { return std::bit_cast<float>(bits); }

// exp(x) for x <= 0 (see gibbs_common.glsl): y = x log2(e) = n + f, |f| <= 1/2, 2^f by a
// degree-4 polynomial with p(0) = 1, 2^n from its exponent bits; 0 below -87. Relative error
// < 1.1e-5 against exp (every float in [-87, 0] checked).
inline float exp_neg(float x) {
  if (x < f32(0xc2ae0000u)) return 0.0f;
  float y = x * f32(0x3fb8aa3bu);
  float n = std::floor(y + 0.5f);
  float f = y - n;
  float p = f32(0x3c1e372eu);
  p = p * f + f32(0x3d64b6afu);
  p = p * f + f32(0x3e75fd9fu);
  p = p * f + f32(0x3f317169u);
  p = p * f + 1.0f;
  return p * std::bit_cast<float>(uint32_t(int32_t(n) + 127) << 23);
}

// One draw: `packed` = neighbour counts per label (8 bits each, label l at bits 8l), `degree`
// = number of neighbours; ef = Ef of road, rough, obstacle; u in [0, 1).
inline uint8_t gibbs_choose(uint32_t packed, uint32_t degree, const float* ef, float alpha,
                            float inv_t, float u) {
  int d = int(degree);
  float e0 = float(d - 2 * int(packed & 255u)) + alpha * ef[0];
  float e1 = float(d - 2 * int((packed >> 8) & 255u)) + alpha * ef[1];
  float e2 = float(d - 2 * int((packed >> 16) & 255u)) + alpha * ef[2];
  float emin = std::min(e0, std::min(e1, e2));
  float w0 = exp_neg((emin - e0) * inv_t);
  float w1 = exp_neg((emin - e1) * inv_t);
  float w2 = exp_neg((emin - e2) * inv_t);
  float c01 = w0 + w1;
  float total = c01 + w2;
  float t = u * total;
  return t < w0 ? 0 : (t < c01 ? 1 : 2);
}

// Neighbour counts of cell (x, y) in a rows x cols label grid, as count_neighbours() in GLSL.
template <class Label>
inline uint32_t count_neighbours(const Label* labels, int x, int y, int rows, int cols, bool eight,
                                 uint32_t& degree) {
  uint32_t packed = 0;
  degree = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    int ny = y + dy;
    if (ny < 0 || ny >= rows) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      if ((dx == 0 && dy == 0) || (!eight && dx != 0 && dy != 0)) continue;
      int nx = x + dx;
      if (nx < 0 || nx >= cols) continue;
      packed += 1u << (8u * uint32_t(labels[ny * cols + nx]));
      degree += 1;
    }
  }
  return packed;
}

}  // namespace vkt::mrf
