// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/training_split.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "host/fusion/drive_log.h"

namespace vkt::fusion {

std::vector<uint8_t> test_mask_for(const std::vector<int32_t>& truth, double train_fraction,
                                   TrainSplit split) {
  if (!(train_fraction > 0 && train_fraction < 1))
    throw std::invalid_argument("--train-fraction must be in (0, 1)");
  std::array<size_t, kTerrainCount> total{}, used{};
  for (int32_t t : truth)
    if (t >= 0) ++total[t];
  std::vector<uint8_t> test(truth.size(), 1);
  auto take = [&](size_t j) {
    test[j] = 0;
    ++used[truth[j]];
  };
  if (split == TrainSplit::Run) {
    for (size_t a = 0; a < truth.size();) {
      size_t b = a + 1;
      while (b < truth.size() && truth[b] == truth[a]) ++b;
      if (truth[a] >= 0 && b - a >= 2) {  // a run of one patch stays a test patch
        size_t want = std::min(
            b - a - 1, std::max<size_t>(1, size_t(std::ceil(train_fraction * double(b - a)))));
        for (size_t j = a; j < a + want; ++j) take(j);
      }
      a = b;
    }
  }
  // Terrain split, and the top-up to 2 training patches per terrain for the run split.
  for (size_t j = 0; j < truth.size(); ++j) {
    int32_t t = truth[j];
    if (t < 0 || !test[j]) continue;
    size_t want = std::max<size_t>(
        2, split == TrainSplit::Terrain ? size_t(std::ceil(train_fraction * double(total[t]))) : 0);
    if (used[t] < want && used[t] + 1 < total[t]) take(j);  // keep at least one test patch
  }
  return test;
}

std::vector<int32_t> stretch_ids(const std::vector<int32_t>& truth) {
  std::vector<int32_t> run(truth.size(), 0);
  for (size_t j = 1; j < truth.size(); ++j) run[j] = run[j - 1] + (truth[j] != truth[j - 1]);
  return run;
}

std::vector<int32_t> training_patch_folds(const std::vector<int32_t>& truth,
                                          const std::vector<uint8_t>& test, uint32_t folds) {
  std::vector<int32_t> fold(truth.size(), -1);
  for (size_t a = 0; a < truth.size();) {
    size_t b = a + 1;
    while (b < truth.size() && truth[b] == truth[a]) ++b;
    std::vector<size_t> list;
    for (size_t j = a; j < b; ++j)
      if (!test[j] && truth[j] >= 0) list.push_back(j);
    for (size_t i = 0; i < list.size(); ++i) fold[list[i]] = int32_t(i * folds / list.size());
    a = b;
  }
  return fold;
}

std::string too_few_patches_warning(const std::vector<int32_t>& truth,
                                    const std::vector<uint8_t>& test_mask, size_t min_patches) {
  if (truth.size() != test_mask.size())
    throw std::invalid_argument("too_few_patches_warning: truth and test mask differ in length");
  std::array<size_t, kTerrainCount> patches{}, stretches{};
  std::array<bool, kTerrainCount> present{};
  for (size_t j = 0; j < truth.size(); ++j) {
    int32_t t = truth[j];
    if (t < 0 || t >= kTerrainCount) continue;
    present[t] = true;
    if (test_mask[j]) continue;
    ++patches[t];
    // A new stretch's training patches: the first training patch after another terrain.
    bool same_run = false;
    for (size_t i = j; i-- > 0 && truth[i] == t;)
      if (!test_mask[i]) {
        same_run = true;
        break;
      }
    stretches[t] += !same_run;
  }
  std::string list;
  for (int t = 0; t < kTerrainCount; ++t) {
    if (!present[t] || (patches[t] >= min_patches && stretches[t] >= 2)) continue;
    list += std::string(list.empty() ? "" : ", ") + terrain_name(t) + " " +
            std::to_string(patches[t]) + " in " + std::to_string(stretches[t]) +
            (stretches[t] == 1 ? " stretch" : " stretches");
  }
  if (list.empty()) return {};
  return "few training patches (" + list + "; want >= " + std::to_string(min_patches) +
         " in >= 2 stretches each): held-out estimates are uncertain; drive longer (--minutes) or "
         "raise --train-fraction";
}

}  // namespace vkt::fusion
