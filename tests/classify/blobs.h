// SPDX-License-Identifier: Apache-2.0
// Synthetic labelled data for the classifier tests: Gaussian blobs, one per class, with
// arbitrary int32 labels (negative and large ones too: labels must come back unchanged).
#pragma once
#include <cstdint>
#include <random>
#include <vector>

namespace vkt::classify::test_data {

struct Labelled {
  std::vector<float> x;  // n x dims
  std::vector<int32_t> y;
  uint32_t dims = 0;
  size_t rows() const { return y.size(); }
};

inline Labelled blobs(size_t n, uint32_t dims, const std::vector<int32_t>& labels, double spread,
                      uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, spread);
  std::uniform_real_distribution<double> centre(-1.0, 1.0);
  std::vector<std::vector<double>> centres(labels.size(), std::vector<double>(dims));
  std::mt19937 centre_rng(1234);  // the same centres for train and test sets
  for (auto& c : centres)
    for (auto& v : c) v = centre(centre_rng);
  Labelled out;
  out.dims = dims;
  for (size_t i = 0; i < n; ++i) {
    size_t c = rng() % labels.size();
    out.y.push_back(labels[c]);
    for (uint32_t d = 0; d < dims; ++d) out.x.push_back(float(centres[c][d] + noise(rng)));
  }
  return out;
}

}  // namespace vkt::classify::test_data
