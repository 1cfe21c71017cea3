// SPDX-License-Identifier: Apache-2.0
// Random test fields for the MRF tests: blocky ground truth, noisy Gaussian features, some
// cells without returns, and a matching random class model.
#pragma once
#include <random>
#include <vector>

#include "host/mrf/energy.h"
#include "host/mrf/gibbs_math.h"

namespace vkt::mrf::test {

struct RandomField {
  int rows = 0, cols = 0, stride = 4;
  std::vector<float> values;
  std::vector<uint8_t> truth;
  EnergyModel model;
  FeatureGrid grid() const { return {rows, cols, stride, values}; }
};

inline RandomField random_field(int rows, int cols, uint32_t seed, float noise = 1.0f,
                                float empty_fraction = 0.1f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  RandomField f;
  f.rows = rows;
  f.cols = cols;
  f.model.feature_index = {1, 2, 3};
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      f.model.mean[c].push_back(float(c) * 1.5f + uni(rng) - 0.5f);
      f.model.stddev[c].push_back(0.5f + uni(rng));
    }
  }
  f.model.prepare(f.stride);
  // Blocks of 5 x 5 cells of one class.
  std::vector<uint8_t> block_class(size_t((rows / 5 + 1) * (cols / 5 + 1)));
  for (auto& b : block_class) b = uint8_t(rng() % 3);
  f.values.assign(size_t(rows) * cols * f.stride, 0.0f);
  f.truth.assign(size_t(rows) * cols, 3);
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) {
      size_t i = size_t(y) * cols + x;
      float* v = f.values.data() + i * f.stride;
      if (uni(rng) < empty_fraction) continue;  // no returns: count 0
      uint8_t c = block_class[size_t(y / 5) * (cols / 5 + 1) + x / 5];
      f.truth[i] = c;
      v[0] = float(1 + rng() % 50);
      for (int k = 0; k < 3; ++k)
        v[1 + k] = f.model.mean[c][k] + noise * f.model.stddev[c][k] * gauss(rng);
    }
  }
  return f;
}

}  // namespace vkt::mrf::test
