// SPDX-License-Identifier: Apache-2.0
// The comparison of the fusion's choice rules (host/eval, evaluation): each rule's pick
// fused and scored on the test patches, the configured one's as run_fusion fused it; and,
// disabled, the comparison of host/fusion/README.md ("Choosing when the held-out estimates are
// uncertain"), run by hand:
//   VKT_RULE_SEEDS="11 12 13 14 21 22 23 24" VKT_RULE_MINUTES="1 2 4"
//     build/bin/test_eval --gtest_also_run_disabled_tests
//     --gtest_filter='*CompareChoiceRules*'
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "host/fusion/pipeline.h"
#include "host/eval/fusion_choice.h"
#include "host/sim/drive_sim.h"

namespace vkt::eval {
namespace {

using fusion::FuseConfig;
using fusion::FuseResult;

fusion::DriveLog simulate(uint64_t seed, double minutes, bool balanced = true) {
  sim::DriveSimConfig c;
  c.seed = seed;
  c.minutes = minutes;
  c.balanced_route = balanced;
  return sim::simulate_drive(c);
}

double best_sensor(const FuseResult& r) {
  double best = 0;
  for (const fusion::SensorOutcome& o : r.sensor) best = std::max(best, o.accuracy.average);
  return best;
}

TEST(ChoiceRules, EveryRulesPickScoredTheConfiguredOneAsRunFusionFusedIt) {
  const fusion::DriveLog log = simulate(3, 0.45);
  FuseConfig config;
  config.train_fraction = 0.3;
  for (FuseConfig::ChoiceRule rule :
       {FuseConfig::ChoiceRule::Guarded, FuseConfig::ChoiceRule::Argmax}) {
    config.choice_rule = rule;
    const FuseResult r = fusion::run_fusion(log, config, nullptr);
    const std::vector<ChoiceRuleOutcome> rules = compare_choice_rules(r, config);
    ASSERT_EQ(rules.size(), fusion::kChoiceRuleCount);
    for (size_t k = 0; k < rules.size(); ++k) {
      EXPECT_EQ(rules[k].rule, fusion::choice_rule_name(FuseConfig::ChoiceRule(k)));
      EXPECT_EQ(rules[k].choice, r.fusion_cv[r.rule_pick[k]].name);
      EXPECT_GE(rules[k].accuracy, 0.0);
      EXPECT_LE(rules[k].accuracy, 1.0);
    }
    EXPECT_EQ(rules[size_t(rule)].choice, r.fusion_choice);
    EXPECT_EQ(rules[size_t(rule)].accuracy, r.fused.average);
  }
  config.choose_by_cv = false;  // no choice: nothing to compare
  EXPECT_TRUE(compare_choice_rules(fusion::run_fusion(log, config, nullptr), config).empty());
}

std::vector<double> numbers(const char* env, const char* fallback) {
  std::istringstream in(std::getenv(env) ? std::getenv(env) : fallback);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

// One line per drive: each sensor's and each rule's accuracy on the test patches (%), the
// rule's pick, and the NestedSe margin with its standard error (held-out, training patches).
TEST(ChoiceRules, DISABLED_CompareChoiceRules) {
  for (double minutes : numbers("VKT_RULE_MINUTES", "1 2 4"))
    for (double seed : numbers("VKT_RULE_SEEDS", "11 12 13 14")) {
      const bool balanced = !std::getenv("VKT_RULE_ROUTE_INDEPENDENT");
      const fusion::DriveLog log = simulate(uint64_t(seed), minutes, balanced);
      FuseConfig config;
      if (std::getenv("VKT_RULE_START_FORWARD"))
        config.icm_start = fusion::ChainMrf::Start::Forward;
      if (std::getenv("VKT_RULE_START_UNARY")) config.icm_start = fusion::ChainMrf::Start::Unary;
      FuseResult r;
      try {
        r = fusion::run_fusion(log, config, nullptr);
      } catch (const std::exception& e) {
        std::printf("rules minutes %g seed %g: %s\n", minutes, seed, e.what());
        continue;
      }
      std::printf("rules minutes %g seed %g patches %zu warn %d one-stretch %d best %.1f |",
                  minutes, seed, r.patches, int(!r.warnings.empty()), int(r.fusion_uncertain),
                  100 * best_sensor(r));
      for (int s = 0; s < fusion::kSensorCount; ++s)
        std::printf(" %s %.1f", fusion::sensor_key(s), 100 * r.sensor[s].accuracy.average);
      std::printf(" |");
      for (const ChoiceRuleOutcome& o : compare_choice_rules(r, config))
        std::printf(" %s %s %.1f", o.rule.c_str(), o.choice.c_str(), 100 * o.accuracy);
      std::printf(" | margin %.3f se %.3f |", r.fusion_margin, r.fusion_margin_se);
      for (const fusion::FusionCandidate& c : r.fusion_cv)
        std::printf(" %s %.3f", c.name.c_str(), c.cv_accuracy);
      std::printf("\n");
      std::fflush(stdout);
    }
}

}  // namespace
}  // namespace vkt::eval
