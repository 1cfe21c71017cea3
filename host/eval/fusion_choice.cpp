// SPDX-License-Identifier: Apache-2.0
#include "host/eval/fusion_choice.h"

namespace vkt::eval {

std::vector<ChoiceRuleOutcome> compare_choice_rules(const fusion::FuseResult& r,
                                                    const fusion::FuseConfig& config) {
  using fusion::FuseConfig;
  std::vector<ChoiceRuleOutcome> out;
  if (r.fusion_cv.empty()) return out;
  for (size_t k = 0; k < fusion::kChoiceRuleCount; ++k) {
    const fusion::FusionCandidate& c = r.fusion_cv[r.rule_pick[k]];
    std::vector<int32_t> x = fusion::fuse_patches(r.sensor, c.weight, c.cost, config).labels;
    out.push_back({fusion::choice_rule_name(FuseConfig::ChoiceRule(k)), c.name,
                   fusion::accuracy(r.truth, x, r.test_mask).average});
  }
  return out;
}

}  // namespace vkt::eval
