// The held-out choice of the fused labels' weights (FuseConfig::choice_rule, issue 19: "it never
// falls below the best single sensor, whatever the size of the training set") on short simulated
// drives, CPU reference; and, disabled, the comparison of the choice rules of
// host/fusion/README.md ("Fusion that holds"), run by hand:
//   VKT_RULE_SEEDS="11 12 13 14 21 22 23 24" VKT_RULE_MINUTES="1 2 4"
//     build/bin/test_fusion --gtest_also_run_disabled_tests --gtest_filter='*CompareChoiceRules*'
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "host/fusion/pipeline.h"
#include "host/sim/drive_sim.h"

namespace vkt::fusion {
namespace {

DriveLog simulate(uint64_t seed, double minutes, bool balanced = true) {
  sim::DriveSimConfig c;
  c.seed = seed;
  c.minutes = minutes;
  c.balanced_route = balanced;
  return sim::simulate_drive(c);
}

double best_sensor(const FuseResult& r) {
  double best = 0;
  for (int s = 0; s < kSensorCount; ++s) best = std::max(best, r.sensor[s].accuracy.average);
  return best;
}

// Seed 3, 1 minute (~90 patches, 5-8 training patches a terrain): the argmax of the held-out
// accuracies picked mrf-confusion, whose costs were scored on the labels they were fitted on,
// and fused 25.0 % against the camera's 63.2 % (session 6). The default rule must not fall
// below the best single sensor on the test patches.
TEST(FusionChoice, OneMinuteDriveNeverBelowTheBestSensor) {
  const DriveLog log = simulate(3, 1.0);
  FuseConfig config;
  FuseResult r = run_fusion(log, config, nullptr);
  EXPECT_FALSE(r.warnings.empty());  // too few training patches: the estimates are uncertain
  ASSERT_EQ(r.choice_rules.size(), 4u);
  std::ostringstream rules;
  for (const auto& o : r.choice_rules)
    rules << o.rule << " " << o.choice << " " << o.accuracy << "; ";
  EXPECT_GE(r.fused.average, best_sensor(r) - 1e-9)
      << "choice " << r.fusion_choice << " (" << rules.str() << ")";
  EXPECT_EQ(r.choice_rules[size_t(FuseConfig::ChoiceRule::Guarded)].accuracy, r.fused.average);
}

std::vector<double> numbers(const char* env, const char* fallback) {
  std::istringstream in(std::getenv(env) ? std::getenv(env) : fallback);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

// One line per drive: each sensor's and each rule's accuracy on the test patches (%), the
// rule's pick, and the NestedSe margin with its standard error (held-out, training patches).
TEST(FusionChoice, DISABLED_CompareChoiceRules) {
  for (double minutes : numbers("VKT_RULE_MINUTES", "1 2 4"))
    for (double seed : numbers("VKT_RULE_SEEDS", "11 12 13 14")) {
      const bool balanced = !std::getenv("VKT_RULE_ROUTE_INDEPENDENT");
      const DriveLog log = simulate(uint64_t(seed), minutes, balanced);
      FuseConfig config;
      if (std::getenv("VKT_RULE_START_FORWARD")) config.icm_start = ChainMrf::Start::Forward;
      if (std::getenv("VKT_RULE_START_UNARY")) config.icm_start = ChainMrf::Start::Unary;
      FuseResult r;
      try {
        r = run_fusion(log, config, nullptr);
      } catch (const std::exception& e) {
        std::printf("rules minutes %g seed %g: %s\n", minutes, seed, e.what());
        continue;
      }
      std::printf("rules minutes %g seed %g patches %zu warn %d one-stretch %d best %.1f |",
                  minutes, seed, r.patches, int(!r.warnings.empty()), int(r.fusion_uncertain),
                  100 * best_sensor(r));
      for (int s = 0; s < kSensorCount; ++s)
        std::printf(" %s %.1f", sensor_key(s), 100 * r.sensor[s].accuracy.average);
      std::printf(" |");
      for (const auto& o : r.choice_rules)
        std::printf(" %s %s %.1f", o.rule.c_str(), o.choice.c_str(), 100 * o.accuracy);
      std::printf(" | margin %.3f se %.3f |", r.fusion_margin, r.fusion_margin_se);
      for (const FusionCandidate& c : r.fusion_cv)
        std::printf(" %s %.3f", c.name.c_str(), c.cv_accuracy);
      std::printf("\n");
      std::fflush(stdout);
    }
}

}  // namespace
}  // namespace vkt::fusion
