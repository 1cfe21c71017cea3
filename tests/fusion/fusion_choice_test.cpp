// SPDX-License-Identifier: Apache-2.0
// The held-out choice of the fused labels' weights (FuseConfig::choice_rule, issue 19: "it never
// falls below the best single sensor, whatever the size of the training set") on a short
// simulated drive, CPU reference. The comparison of the rules is evaluation: tests/eval.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "host/fusion/pipeline.h"
#include "host/sim/drive_sim.h"

namespace vkt::fusion {
namespace {

// Seed 3, 1 minute (~90 patches, 5-8 training patches a terrain): the argmax of the held-out
// accuracies picked mrf-confusion, whose costs were scored on the labels they were fitted on,
// and fused 25.0 % against the camera's 63.2 % (session 6). The default rule must not fall
// below the best single sensor on the test patches.
TEST(FusionChoice, OneMinuteDriveNeverBelowTheBestSensor) {
  sim::DriveSimConfig c;
  c.seed = 3;
  c.minutes = 1.0;
  c.balanced_route = true;
  FuseResult r = run_fusion(sim::simulate_drive(c), FuseConfig{}, nullptr);
  EXPECT_FALSE(r.warnings.empty());  // too few training patches: the estimates are uncertain
  double best = 0;
  for (const SensorOutcome& o : r.sensor) best = std::max(best, o.accuracy.average);
  std::ostringstream cv;
  for (const FusionCandidate& k : r.fusion_cv) cv << k.name << " " << k.cv_accuracy << "; ";
  EXPECT_GE(r.fused.average, best - 1e-9)
      << "choice " << r.fusion_choice << " (" << cv.str() << ")";
  EXPECT_EQ(r.fusion_cv[r.rule_pick[size_t(FuseConfig::ChoiceRule::Guarded)]].name,
            r.fusion_choice);
}

}  // namespace
}  // namespace vkt::fusion
