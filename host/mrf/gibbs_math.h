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

// exp(x) for x <= 0 (see gibbs_common.glsl): range reduction by ln2 in two parts, Taylor
// degree 6, 2^n from its exponent bits; 0 below -87. Relative error < 2e-7 against expf.
inline float exp_neg(float x) {
  if (x < f32(0xc2ae0000u)) return 0.0f;
  float n = std::floor(x * f32(0x3fb8aa3bu) + 0.5f);
  float r = x - n * f32(0x3f317200u);
  r = r - n * f32(0x35bfbe8eu);
  float p = f32(0x3ab60b61u);
  p = p * r + f32(0x3c088889u);
  p = p * r + f32(0x3d2aaaabu);
  p = p * r + f32(0x3e2aaaabu);
  p = p * r + 0.5f;
  p = p * r + 1.0f;
  p = p * r + 1.0f;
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
