// SPDX-License-Identifier: Apache-2.0
// The update rule on a sequence with known transitions and planted misclassifications, against
// values worked out by hand (the derivations are in the comments).
#include "host/classify/update_rule.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace vkt::classify {
namespace {

// truth: terrain 0 for samples 0-7, 1 for 8-15, 2 for 16-23 (transitions at 8 and 16).
// predicted: truth with misclassifications planted at 3 (says 2) and 10 (says 0).
std::vector<int32_t> truth() {
  std::vector<int32_t> t(24);
  for (int i = 0; i < 24; ++i) t[i] = i / 8;
  return t;
}
std::vector<int32_t> predicted() {
  auto p = truth();
  p[3] = 2;
  p[10] = 0;
  return p;
}

TEST(UpdateRuleTest, WindowOfOneFollowsTheClassifier) {
  // Modes = predictions: switches at 0 (0 ok), 3 (2 wrong), 4 (0 ok), 8 (1 ok), 10 (0 wrong),
  // 11 (1 ok), 16 (2 ok): 5 of 7 accurate; both transitions caught at once.
  auto s = evaluate_update_rule(predicted(), truth(), 1, 0.5);
  EXPECT_EQ(s.switches, 7u);
  EXPECT_EQ(s.accurate_switches, 5u);
  EXPECT_DOUBLE_EQ(s.robustness, 5.0 / 7.0);
  EXPECT_DOUBLE_EQ(s.sensitivity, 0.0);
  EXPECT_EQ(s.max_delay, 0u);
  EXPECT_EQ(s.first_mode_at, 0);
}

TEST(UpdateRuleTest, ThreeOfThreeAtTwoThirds) {
  // n = 3, eta = 0.6: 2 of 3 needed. First mode 0 at t = 2; windows [0,0,2], [0,2,0], [2,0,0]
  // keep 0. t = 8 [0,0,1]: 0; t = 9 [0,1,1]: switch to 1 (delay 1); t = 10..12 keep 1;
  // t = 16 [1,1,2]: 1; t = 17 [1,2,2]: switch to 2 (delay 1). 3 switches, all accurate.
  auto p = predicted();
  auto modes = apply_update_rule(p, 3, 0.6);
  EXPECT_EQ(modes[0], kNoMode);
  EXPECT_EQ(modes[1], kNoMode);
  EXPECT_EQ(modes[2], 0);
  EXPECT_EQ(modes[3], 0);
  EXPECT_EQ(modes[8], 0);
  EXPECT_EQ(modes[9], 1);
  EXPECT_EQ(modes[10], 1);
  EXPECT_EQ(modes[16], 1);
  EXPECT_EQ(modes[17], 2);
  auto s = evaluate_update_rule(p, truth(), 3, 0.6);
  EXPECT_EQ(s.switches, 3u);
  EXPECT_DOUBLE_EQ(s.robustness, 1.0);
  EXPECT_DOUBLE_EQ(s.sensitivity, 1.0);
  EXPECT_EQ(s.max_delay, 1u);
  EXPECT_EQ(s.first_mode_at, 2);
  EXPECT_EQ(s.transitions, 2u);
  EXPECT_EQ(s.missed, 0u);
}

TEST(UpdateRuleTest, UnanimousWindowWaitsLonger) {
  // n = 3, eta = 1: 3 of 3. The planted 0 at 10 spoils windows up to t = 12: switch to 1 at
  // t = 13 (delay 5); switch to 2 at t = 18 (delay 2). Sensitivity 3.5, max delay 5.
  auto s = evaluate_update_rule(predicted(), truth(), 3, 1.0);
  EXPECT_DOUBLE_EQ(s.robustness, 1.0);
  EXPECT_DOUBLE_EQ(s.sensitivity, 3.5);
  EXPECT_EQ(s.max_delay, 5u);
}

TEST(UpdateRuleTest, TiesKeepTheCurrentMode) {
  // n = 4, eta = 0.5: t = 9 [0,0,1,1] and t = 10 [0,1,1,0] tie, mode 0 is held; t = 11
  // [1,1,0,1] switches to 1 (delay 3); t = 17 [1,1,2,2] ties, holds 1; t = 18 switches (delay 2).
  auto s = evaluate_update_rule(predicted(), truth(), 4, 0.5);
  EXPECT_DOUBLE_EQ(s.robustness, 1.0);
  EXPECT_DOUBLE_EQ(s.sensitivity, 2.5);
  EXPECT_EQ(s.max_delay, 3u);
}

TEST(UpdateRuleTest, MissedTransitionIsCountedUpToTheNext) {
  // n = 20 on 24 samples with eta = 1: never 20 equal in a row -> no mode at all.
  auto s = evaluate_update_rule(predicted(), truth(), 20, 1.0);
  EXPECT_EQ(s.switches, 0u);
  EXPECT_EQ(s.robustness, 0.0);
  EXPECT_EQ(s.missed, 2u);
  EXPECT_DOUBLE_EQ(s.sensitivity, 8.0);  // (16 - 8) and (24 - 16)
}

TEST(UpdateRuleTest, ParetoSetAndChoice) {
  // n = 1 (any eta) is the only way to delay 0 (robustness 5/7); every n >= 2 needs at least one
  // sample of the new terrain beyond the transition, and n = 2 reaches robustness 1 at delay 1.
  auto search = pareto_search(predicted(), truth());
  ASSERT_EQ(search.all.size(), 20u * 21u);
  const auto& c = search.all[search.chosen];
  EXPECT_EQ(c.n, 2u);
  EXPECT_DOUBLE_EQ(c.eta, 0.5);
  EXPECT_DOUBLE_EQ(c.robustness, 1.0);
  EXPECT_DOUBLE_EQ(c.sensitivity, 1.0);
  auto on_front = [&](uint32_t n, double eta) {
    return std::any_of(search.pareto.begin(), search.pareto.end(), [&](size_t i) {
      return search.all[i].n == n && std::abs(search.all[i].eta - eta) < 1e-12;
    });
  };
  EXPECT_TRUE(on_front(1, 0.5));
  EXPECT_TRUE(on_front(1, 1.0));
  EXPECT_TRUE(on_front(3, 0.6));
  EXPECT_FALSE(on_front(3, 1.0));
  EXPECT_FALSE(on_front(4, 0.5));
  for (size_t i : search.pareto) {
    const auto& s = search.all[i];
    EXPECT_TRUE((s.robustness == 1.0 && s.sensitivity == 1.0) ||
                (s.n == 1 && s.sensitivity == 0.0));
  }
}

TEST(UpdateRuleTest, RejectsBadInput) {
  auto p = predicted(), t = truth();
  EXPECT_THROW(evaluate_update_rule(p, std::span<const int32_t>(t).first(5), 3, 0.6),
               std::invalid_argument);
  EXPECT_THROW(evaluate_update_rule({}, {}, 3, 0.6), std::invalid_argument);
  EXPECT_THROW(apply_update_rule(p, 0, 0.6), std::invalid_argument);
  EXPECT_THROW(apply_update_rule(p, 3, 1.5), std::invalid_argument);
  EXPECT_THROW(apply_update_rule(p, 3, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace vkt::classify
