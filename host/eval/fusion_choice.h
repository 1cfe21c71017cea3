// SPDX-License-Identifier: Apache-2.0
// Pipeline B's offline comparison of the fusion's choice rules (FuseConfig::ChoiceRule;
// host/fusion/README.md, "Choosing when the held-out estimates are uncertain"): evaluation, not
// onboard. run_fusion (host/fusion) fuses with the configured rule's pick and records every
// rule's (FuseResult::rule_pick); this fuses every patch with each pick and scores it against
// the test patches' truth, which a vehicle never has. `vkterrain fuse` writes it to fusion.json
// (choice_rules); tests/eval's disabled case compares the rules on development drives.
#pragma once
#include <string>
#include <vector>

#include "host/fusion/pipeline.h"

namespace vkt::eval {

struct ChoiceRuleOutcome {
  std::string rule;    // choice_rule_name
  std::string choice;  // the candidate it picks (FusionCandidate::name)
  double accuracy;     // the fused mean per-terrain recall on the test patches
};

// One per ChoiceRule, in the enum's order; empty where run_fusion made no choice (choose_by_cv or
// svm_search off). config: the one run_fusion ran with (its minimiser and ICM start).
std::vector<ChoiceRuleOutcome> compare_choice_rules(const fusion::FuseResult& r,
                                                    const fusion::FuseConfig& config);

}  // namespace vkt::eval
