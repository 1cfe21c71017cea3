// SPDX-License-Identifier: Apache-2.0
// Which road patches pipeline B trains on (001 Sec. 4.3.1: "a small part of the data sets were
// used for training and all the others were arranged in collecting sequence"), and the
// stretches and folds the held-out estimates are cut along.
//
// TrainSplit::Run (default): the first train_fraction of every run of one terrain (a stretch:
// maximal sequence of patches with the same true terrain) in driving order, at least one patch
// per run, at least one test patch left per run, at least 2 per terrain; so the training part
// samples every stretch's speed, ISO class and texture, as 001's several data sets per terrain
// did. TrainSplit::Terrain (session 1-2): the first train_fraction of each terrain's patches in
// driving order (at least 2), which on a 4-minute drive is about one stretch per terrain, one
// speed. All other patches are the test patches the accuracies are computed on.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace vkt::fusion {

enum class TrainSplit { Run, Terrain };

// Training patches -> 0 in the returned test mask, test patches -> 1.
std::vector<uint8_t> test_mask_for(const std::vector<int32_t>& truth, double train_fraction,
                                   TrainSplit split = TrainSplit::Run);

// Per patch, the index of its stretch (run of one true terrain) in driving order.
std::vector<int32_t> stretch_ids(const std::vector<int32_t>& truth);

// The fold of each training patch (-1: test patch or no truth): every stretch's training patches
// in `folds` contiguous blocks, block k of each stretch in fold k (the held-out labels' folds).
std::vector<int32_t> training_patch_folds(const std::vector<int32_t>& truth,
                                          const std::vector<uint8_t>& test, uint32_t folds);

// The one-line warning for terrains whose training patches are fewer than min_patches or lie in
// a single stretch (run of one terrain), empty when every terrain has enough; names each such
// terrain with its patch and stretch counts.
std::string too_few_patches_warning(const std::vector<int32_t>& truth,
                                    const std::vector<uint8_t>& test_mask, size_t min_patches);

}  // namespace vkt::fusion
