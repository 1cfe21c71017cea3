// SPDX-License-Identifier: Apache-2.0
// The fused labels' weights chosen by cross-validation on the training patches
// (FuseConfig::choose_by_cv and choice_rule; host/fusion/README.md, "Fusion that holds"). Each
// sensor's held-out labels of the training patches (sensor_training.h) are fused by the chain
// MRF with every candidate set of weights and costs: mrf-confusion (equal weights, each
// sensor's held-out confusion costs), mrf (the configured sensor_weights), mrf-held-out (the
// log-odds weights of each sensor's held-out patch accuracy), mrf-equal, mrf-class-precision,
// and each sensor alone (kSoleSensorWeight on it, 0 on the others). The fitted candidates
// (mrf-confusion, mrf-held-out) are also scored by nested cross-validation: fold k's patches
// fused with costs / weights fitted on the other folds' held-out labels. Each ChoiceRule then
// picks one from those scores.
#pragma once
#include <cstdint>
#include <vector>

#include "host/fusion/pipeline.h"

namespace vkt::fusion {

// Sets r.fusion_cv (every candidate), r.rule_pick (each rule's pick), r.fusion_choice, the
// margin of the best fusion candidate over the best sensor alone and its standard error, and
// every sensor's label_weight and cost to config.choice_rule's pick. uncertain: a terrain's
// training patches lie in one stretch (the guarded rule's condition). Needs every sensor's
// cv_patches.
void choose_fusion(const FuseConfig& config, FuseResult& r, bool uncertain);

// The standard error of the difference in mean per-terrain recall between two label sets on the
// patches with truth >= 0 (run: each patch's stretch id), paired by patch: d_j = [a_j right] - [b_j
// right]. by_stretch false: patches as independent units, per terrain the sample variance of d over
// its n_t patches / n_t (a terrain of one patch counts 1). by_stretch true (cluster-robust,
// stretches as the units: the patches of one stretch share its speed, texture and nuisances): per
// terrain with K >= 2 stretches, K / (K - 1) sum_k (D_k - n_k dbar)^2 / N^2 (D_k, n_k: stretch k's
// sum of d and patch count, N = sum n_k); a terrain in one stretch counts 1 (no evidence beyond
// that stretch). Var = sum_t var_t / T^2 over the T terrains present.
double paired_recall_se(const std::vector<int32_t>& truth, const std::vector<int32_t>& run,
                        const std::vector<int32_t>& a, const std::vector<int32_t>& b,
                        bool by_stretch);

}  // namespace vkt::fusion
