// SPDX-License-Identifier: Apache-2.0
// Majority vote and the chain MRF of 001 (host/fusion/fusion.h) on hand cases and on
// synthetic per-sensor labels and probabilities.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "host/fusion/fusion.h"
#include "host/fusion/pipeline.h"
#include "host/fusion/road_models.h"
#include "host/fusion/sensor_features.h"

namespace vkt::fusion {
namespace {

TEST(MajorityVote, MostFrequentLabelWinsTiesGoToTheMoreProbable) {
  std::vector<int32_t> patch{0, 0, 0, 1, 1, 2, -1, 7};
  std::vector<int32_t> label{2, 2, 1, 0, 3, 1, 0, 0};
  std::vector<float> prob{0.1f, 0.1f, 0.7f,  0.1f,  0.2f, 0.1f, 0.6f, 0.1f,
                          0.1f, 0.5f, 0.3f,  0.1f,                           // patch 0
                          0.6f, 0.1f, 0.1f,  0.2f,  0.1f, 0.1f, 0.1f, 0.7f,  // patch 1: tie 0/3
                          0.1f, 0.8f, 0.05f, 0.05f,                          // patch 2
                          1,    0,    0,     0,     1,    0,    0,    0};    // ignored
  PatchLabels v = majority_vote(patch, label, prob, 4, 4);
  ASSERT_EQ(v.size(), 4u);
  EXPECT_EQ(v.label[0], 2);
  EXPECT_NEAR(v.confidence[0], (0.7 + 0.6 + 0.3) / 3, 1e-6);
  EXPECT_EQ(v.label[1], 3);  // tie: summed probability 0.2 + 0.7 > 0.6 + 0.1
  EXPECT_NEAR(v.confidence[1], 0.45, 1e-6);
  EXPECT_EQ(v.label[2], 1);
  EXPECT_EQ(v.label[3], -1);  // no samples
  EXPECT_EQ(v.confidence[3], 0.0f);
}

TEST(MajorityVote, BadInputIsRejected) {
  std::vector<int32_t> patch{0, 1}, label{0, 9};
  EXPECT_THROW(majority_vote(patch, label, {}, 2, 4), std::invalid_argument);
  std::vector<int32_t> one{0};
  EXPECT_THROW(majority_vote(patch, one, {}, 2, 4), std::invalid_argument);
  std::vector<float> short_probs{1, 0, 0};
  std::vector<int32_t> ok{0, 1};
  EXPECT_THROW(majority_vote(patch, ok, short_probs, 2, 4), std::invalid_argument);
}

PatchLabels patches(std::vector<int32_t> l, float c) {
  PatchLabels p;
  p.label = std::move(l);
  p.confidence.assign(p.label.size(), c);
  return p;
}

TEST(ChainMrf, OneHotDifferenceIsThePottsIndicator) {
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b) EXPECT_EQ(label_differs(a, b), a == b ? 0.0 : 1.0);
  EXPECT_EQ(one_hot(0), 0b1000);
  EXPECT_EQ(one_hot(3), 0b0001);
}

TEST(ChainMrf, HandCaseEnergyAndIcm) {
  ChainMrf m;
  m.forward = patches({0, 1, 0, 0}, 0.6f);
  m.others = {patches({0, 0, 0, 0}, 0.9f), patches({0, 0, 2, 0}, 0.5f),
              patches({0, 0, 0, 3}, 0.4f)};
  std::vector<int32_t> y = m.forward.label;
  // E(y): Phi 0; Lambda: patch 1: 0.9 + 0.5 + 0.4, patch 2: 0.5, patch 3: 0.4; Psi: 2 changes.
  EXPECT_NEAR(chain_mrf_energy(m, y), 1.8 + 0.5 + 0.4 + 2.0, 1e-6);
  ChainMrfResult r = chain_mrf_icm(m);
  EXPECT_EQ(r.labels, (std::vector<int32_t>{0, 0, 0, 0}));
  // E(all asphalt): Phi 0.6 (patch 1), Lambda 0.5 + 0.4, Psi 0.
  EXPECT_NEAR(r.final_energy, 0.6 + 0.5 + 0.4, 1e-6);
  EXPECT_LT(r.final_energy, r.initial_energy);
  EXPECT_EQ(r.changed, 1u);
}

TEST(ChainMrf, LagOneOnReportIndexedSequencesEqualsLagZeroOnAlignedOnes) {
  std::mt19937 g(5);
  const size_t n = 60;
  ChainMrf aligned;
  aligned.forward = patches(std::vector<int32_t>(n), 0);
  aligned.others.assign(3, patches(std::vector<int32_t>(n), 0));
  for (size_t i = 0; i < n; ++i) {
    aligned.forward.label[i] = int(g() % 4);
    aligned.forward.confidence[i] = float(g() % 1000) / 1000.0f;
    for (auto& o : aligned.others) {
      o.label[i] = int(g() % 4);
      o.confidence[i] = float(g() % 1000) / 1000.0f;
    }
  }
  ChainMrf shifted = aligned;
  shifted.lag = 1;
  for (auto& o : shifted.others) {  // report-indexed: the record of patch i sits at i - 1
    o.label.erase(o.label.begin());
    o.label.push_back(-1);
    o.confidence.erase(o.confidence.begin());
    o.confidence.push_back(0);
  }
  // With lag 1, x_0 has no partner; give patch 0 the same chance in the aligned run.
  for (auto& o : aligned.others) o.label[0] = -1;
  auto a = chain_mrf_icm(aligned);
  auto b = chain_mrf_icm(shifted);
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_NEAR(a.final_energy, b.final_energy, 1e-9);
}

// Random labels (-1 = missing .. 3) and confidences for all four sensors over n patches.
void randomise_observations(ChainMrf& m, size_t n, std::mt19937& g) {
  m.forward = patches(std::vector<int32_t>(n), 0);
  m.others.assign(3, patches(std::vector<int32_t>(n), 0));
  for (size_t i = 0; i < n; ++i) {
    m.forward.label[i] = int(g() % 5) - 1;
    m.forward.confidence[i] = float(g() % 100) / 100.0f;
    for (auto& o : m.others) {
      o.label[i] = int(g() % 5) - 1;
      o.confidence[i] = float(g() % 100) / 100.0f;
    }
  }
}

TEST(ChainMrf, IcmNeverRaisesTheEnergyAndStops) {
  std::mt19937 g(9);
  for (int trial = 0; trial < 20; ++trial) {
    size_t n = 5 + g() % 50;
    ChainMrf m;
    randomise_observations(m, n, g);
    auto r = chain_mrf_icm(m);
    EXPECT_LE(r.final_energy, r.initial_energy + 1e-12);
    EXPECT_LT(r.sweeps, m.max_sweeps);
    // A local minimum: no single change lowers the energy.
    for (size_t i = 0; i < n; ++i)
      for (int s = 0; s < 4; ++s) {
        auto x = r.labels;
        x[i] = s;
        EXPECT_GE(chain_mrf_energy(m, x), r.final_energy - 1e-9);
      }
  }
}

TEST(ChainMrf, ExactMinimiserFindsTheBruteForceMinimumAndIcmIsNeverBelowIt) {
  std::mt19937 g(17);
  for (int trial = 0; trial < 30; ++trial) {
    size_t n = trial < 15 ? 1 + g() % 6 : 20 + g() % 40;  // short chains: brute force over 4^n
    ChainMrf m;
    m.lag = int(g() % 2);
    m.p = trial % 3 == 0 ? 0.5 : 1.0;
    randomise_observations(m, n, g);
    auto exact = chain_mrf_exact(m);
    auto icm = chain_mrf_icm(m);
    ASSERT_EQ(exact.labels.size(), n);
    EXPECT_NEAR(exact.final_energy, chain_mrf_energy(m, exact.labels), 1e-9);
    EXPECT_LE(exact.final_energy, icm.final_energy + 1e-9);
    EXPECT_DOUBLE_EQ(exact.initial_energy, icm.initial_energy);
    if (n <= 6) {
      double best = 1e300;
      std::vector<int32_t> x(n);
      for (size_t code = 0; code < (size_t(1) << (2 * n)); ++code) {
        for (size_t i = 0; i < n; ++i) x[i] = int32_t((code >> (2 * i)) & 3);
        best = std::min(best, chain_mrf_energy(m, x));
      }
      EXPECT_NEAR(exact.final_energy, best, 1e-9) << "n " << n;
    }
  }
  // A run of y that ICM from x = y cannot leave: LRF1 and one sensor wrong (weights 0.57, 0.6),
  // two sensors right (0.94, 0.85) on 10 patches between right ones.
  const size_t n = 14;
  ChainMrf m;
  m.forward = patches(std::vector<int32_t>(n, 1), 0.9f);
  m.others.assign(3, patches(std::vector<int32_t>(n, 1), 0.9f));
  for (size_t i = 2; i < 12; ++i) {
    m.forward.label[i] = 1, m.forward.confidence[i] = 0.57f;
    m.others[1].label[i] = 1, m.others[1].confidence[i] = 0.6f;
    m.others[0].label[i] = 0, m.others[0].confidence[i] = 0.94f;
    m.others[2].label[i] = 0, m.others[2].confidence[i] = 0.85f;
  }
  EXPECT_EQ(chain_mrf_icm(m).labels, std::vector<int32_t>(n, 1));
  auto e = chain_mrf_exact(m).labels;
  for (size_t i = 0; i < n; ++i) EXPECT_EQ(e[i], i >= 2 && i < 12 ? 0 : 1) << i;
  ChainMrf bad = m;
  bad.others[0].label.pop_back();
  EXPECT_THROW(chain_mrf_exact(bad), std::invalid_argument);
}

// Synthetic sensors: each reports the true terrain of a patch with its own accuracy and a
// confidence that is higher when right. The fused chain must beat every sensor.
TEST(ChainMrf, UnaryStartLeavesAConstantForwardChainThatForwardStartCannot) {
  // LRF1 gives one label everywhere (weak), two others agree on another label for a run of 3
  // patches: from x = y each single change costs 2 p and ICM stays constant; from the weighted
  // vote it starts on the run, which the others' evidence keeps.
  const size_t n = 9;
  ChainMrf m;
  m.forward.label.assign(n, 0);
  m.forward.confidence.assign(n, 0.4f);
  m.others.resize(3);
  for (PatchLabels& o : m.others) {
    o.label.assign(n, 0);
    o.confidence.assign(n, 0.1f);
  }
  for (int k = 0; k < 2; ++k)
    for (size_t j = 3; j < 6; ++j) m.others[k].label[j] = 2, m.others[k].confidence[j] = 0.9f;
  EXPECT_EQ(chain_mrf_icm(m).labels, std::vector<int32_t>(n, 0));
  m.start = ChainMrf::Start::Unary;
  ChainMrfResult u = chain_mrf_icm(m);
  EXPECT_EQ(u.labels, (std::vector<int32_t>{0, 0, 0, 2, 2, 2, 0, 0, 0}));
  m.start = ChainMrf::Start::Forward;
  EXPECT_LT(u.final_energy, chain_mrf_icm(m).final_energy);
  EXPECT_NEAR(chain_mrf_exact(m).final_energy, u.final_energy, 1e-9);
}

TEST(ChainMrf, FusionBeatsEverySensorOnSyntheticLabels) {
  std::mt19937 g(21);
  std::uniform_real_distribution<float> u(0, 1);
  const size_t n = 600;
  std::vector<int32_t> truth(n);
  int t = 0;
  for (size_t i = 0; i < n; ++i) {
    if (i % 25 == 0) t = int(g() % 4);
    truth[i] = t;
  }
  const double rates[4] = {0.68, 0.88, 0.70,
                           0.82};  // LRF1, camera, accelerometer, LRF2 (001 Table 1)
  auto sensor = [&](double rate) {
    PatchLabels p = patches(std::vector<int32_t>(n), 0);
    for (size_t i = 0; i < n; ++i) {
      bool right = u(g) < rate;
      p.label[i] = right ? truth[i] : (truth[i] + 1 + int(g() % 3)) % 4;
      p.confidence[i] = right ? 0.5f + 0.5f * u(g) : 0.3f + 0.5f * u(g);
    }
    return p;
  };
  ChainMrf m;
  m.forward = sensor(rates[0]);
  for (int s = 0; s < 3; ++s) m.others.push_back(sensor(rates[s + 1]));
  auto r = chain_mrf_icm(m);
  double fused = accuracy(truth, r.labels).average;
  EXPECT_GT(fused, accuracy(truth, m.forward.label).average);
  for (const auto& o : m.others) EXPECT_GT(fused, accuracy(truth, o.label).average);
  EXPECT_GT(fused, 0.93);
}

TEST(ChainMrf, ConfusionCostsLetALabelGivenForTwoTerrainsCostLittleAgainstEither) {
  // Rows truth, columns predicted: the sensor calls most asphalt (0) concrete (1).
  std::array<std::array<uint32_t, 4>, 4> conf{
      {{3, 9, 0, 0}, {0, 12, 0, 0}, {0, 0, 12, 0}, {0, 0, 1, 11}}};
  std::vector<double> c = confusion_costs(conf);
  ASSERT_EQ(c.size(), 16u);
  auto cost = [&](int x, int y) { return c[size_t(y) * 4 + x]; };
  for (int k = 0; k < 4; ++k) EXPECT_EQ(cost(k, k), 0.0);
  // P(1 | 1) = 13/16, P(1 | 0) = 10/16, P(1 | 2) = 1/16 (add-one smoothed).
  EXPECT_NEAR(cost(0, 1), std::log(13.0 / 10.0), 1e-12);
  EXPECT_NEAR(cost(2, 1), std::log(13.0), 1e-12);
  EXPECT_LT(cost(0, 1), cost(2, 1));
  for (double v : c) EXPECT_GE(v, 0.0);
  // In the MRF: the cost table replaces f; the Potts table gives 001's energy.
  ChainMrf m;
  m.forward = {{1, 1, 2}, {1, 1, 1}};
  m.others = {PatchLabels{{0, 0, 2}, {1, 1, 1}}, PatchLabels{{1, 1, 2}, {1, 1, 1}},
              PatchLabels{{1, 1, 2}, {1, 1, 1}}};
  std::vector<int32_t> x{0, 0, 2};
  double potts = chain_mrf_energy(m, x);
  std::vector<double> f(16, 1.0);
  for (int k = 0; k < 4; ++k) f[size_t(k) * 5] = 0.0;
  ChainMrf mf = m;
  mf.cost = {f, f, f, f};
  EXPECT_DOUBLE_EQ(chain_mrf_energy(mf, x), potts);
  // Three sensors say concrete, the camera (others[0]) asphalt: with Potts f they win; with the
  // three's confusion costs, "concrete" costs little against asphalt and the camera wins.
  EXPECT_EQ(chain_mrf_icm(m).labels[0], 1);
  ChainMrf mc = m;
  std::vector<double> camera(16, 5.0);
  for (int k = 0; k < 4; ++k) camera[size_t(k) * 5] = 0.0;
  mc.cost = {c, camera, c, c};
  EXPECT_EQ(chain_mrf_icm(mc).labels[0], 0);
  EXPECT_EQ(chain_mrf_exact(mc).labels[0], 0);
  mc.cost[1] = std::vector<double>(3, 1.0);
  EXPECT_THROW(chain_mrf_icm(mc), std::invalid_argument);
}

TEST(SensorWeights, LogOddsOfTheAccuracyClampedToChanceAndOneMinusEps) {
  // w = log(a (C - 1) / (1 - a))
  EXPECT_NEAR(reliability_weight(0.75), std::log(0.75 * 3 / 0.25), 1e-12);  // log 9
  EXPECT_NEAR(reliability_weight(0.9, 2), std::log(9.0), 1e-12);
  EXPECT_NEAR(reliability_weight(0.5), std::log(3.0), 1e-12);
  // Clamped: at or below chance (1/C) -> a = 1/C + eps, a small positive weight; 1 -> 1 - eps.
  double lo = std::log((0.25 + kReliabilityEps) * 3 / (0.75 - kReliabilityEps));
  EXPECT_GT(lo, 0.0);
  EXPECT_NEAR(reliability_weight(0.25), lo, 1e-12);
  EXPECT_NEAR(reliability_weight(0.0), lo, 1e-12);
  EXPECT_NEAR(reliability_weight(-3.0), lo, 1e-12);
  double hi = std::log((1 - kReliabilityEps) * 3 / kReliabilityEps);
  EXPECT_NEAR(reliability_weight(1.0), hi, 1e-12);
  EXPECT_NEAR(reliability_weight(7.0), hi, 1e-12);
  EXPECT_TRUE(std::isfinite(hi));
  EXPECT_NEAR(hi, std::log(297.0), 1e-12);  // eps = 0.01
  // Monotone in a between the clamps.
  for (double a = 0.27; a < 0.99; a += 0.01)
    EXPECT_LT(reliability_weight(a), reliability_weight(a + 0.005)) << a;
  EXPECT_THROW(reliability_weight(std::nan("")), std::invalid_argument);
  EXPECT_THROW(reliability_weight(0.8, 1), std::invalid_argument);
  EXPECT_THROW(reliability_weight(0.8, 4, 0.0), std::invalid_argument);
  EXPECT_THROW(reliability_weight(0.8, 4, 0.4), std::invalid_argument);
  PatchLabels p{{0, 1, -1}, {0.5f, 1.0f, 0.0f}};
  PatchLabels q = scaled(p, 2.0);
  EXPECT_EQ(q.label, p.label);
  EXPECT_EQ(q.confidence, (std::vector<float>{1.0f, 2.0f, 0.0f}));
  EXPECT_THROW(scaled(p, -1.0), std::invalid_argument);
}

TEST(SensorWeights, ReliableSensorsOutvoteTwoUnreliableOnesThatAgreeWrongly) {
  // 40 patches of concrete; the forward scanner and the accelerometer (CV score 0.70 each) say
  // asphalt on patches 10..29, confidently (0.95); the camera and the downward scanner (0.97,
  // 0.99) say concrete there, less confidently (0.8). Probability-only weights: 0.95 + 0.95 >
  // 0.8 + 0.8, the stretch goes wrong; with the reliability factors, the reliable pair wins.
  const size_t n = 40;
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> jitter(-0.03f, 0.03f);
  auto sensor = [&](bool wrong, float conf) {
    PatchLabels p;
    for (size_t i = 0; i < n; ++i) {
      bool bad = wrong && i >= 10 && i < 30;
      p.label.push_back(bad ? 0 : 1);
      p.confidence.push_back(conf + jitter(rng));
    }
    return p;
  };
  PatchLabels lrf1 = sensor(true, 0.95f), accel = sensor(true, 0.95f);
  PatchLabels camera = sensor(false, 0.8f), lrf2 = sensor(false, 0.8f);
  ChainMrf plain{lrf1, {camera, accel, lrf2}};
  ChainMrfResult a = chain_mrf_icm(plain);
  size_t wrong_plain = std::count(a.labels.begin(), a.labels.end(), 0);
  EXPECT_EQ(wrong_plain, 20u);  // the unreliable pair wins the whole stretch
  double w_lrf1 = reliability_weight(0.70), w_accel = reliability_weight(0.70);
  double w_camera = reliability_weight(0.97), w_lrf2 = reliability_weight(0.99);
  ChainMrf rel{scaled(lrf1, w_lrf1),
               {scaled(camera, w_camera), scaled(accel, w_accel), scaled(lrf2, w_lrf2)}};
  ChainMrfResult b = chain_mrf_icm(rel);
  EXPECT_EQ(b.labels, std::vector<int32_t>(n, 1));
  EXPECT_EQ(chain_mrf_exact(rel).labels, std::vector<int32_t>(n, 1));
}

TEST(ChainMrf, MismatchedOrBadInputIsRejected) {
  ChainMrf m;
  m.forward = patches({0, 1, 2}, 0.5f);
  m.others = {patches({0, 1, 2}, 0.5f), patches({0, 1}, 0.5f), patches({0, 1, 2}, 0.5f)};
  EXPECT_THROW(chain_mrf_icm(m), std::invalid_argument);
  m.others[1] = patches({0, 1, 7}, 0.5f);
  EXPECT_THROW(chain_mrf_icm(m), std::invalid_argument);
  m.others[1] = patches({0, 1, 2}, NAN);
  EXPECT_THROW(chain_mrf_icm(m), std::invalid_argument);
}

TEST(Accuracy, PerTerrainRecallAndTheirMean) {
  std::vector<int32_t> truth{0, 0, 0, 0, 1, 1, 2, 3, -1};
  std::vector<int32_t> pred{0, 0, 0, 1, 1, -1, 2, 0, 2};
  Accuracy a = accuracy(truth, pred);
  EXPECT_DOUBLE_EQ(a.per_class[0], 0.75);
  EXPECT_DOUBLE_EQ(a.per_class[1], 0.5);
  EXPECT_DOUBLE_EQ(a.per_class[2], 1.0);
  EXPECT_DOUBLE_EQ(a.per_class[3], 0.0);
  EXPECT_DOUBLE_EQ(a.average, (0.75 + 0.5 + 1.0 + 0.0) / 4);
  std::vector<uint8_t> mask{1, 1, 0, 0, 1, 1, 0, 0, 1};
  Accuracy b = accuracy(truth, pred, mask);
  EXPECT_DOUBLE_EQ(b.per_class[0], 1.0);
  EXPECT_TRUE(std::isnan(b.per_class[2]));
  EXPECT_DOUBLE_EQ(b.average, 0.75);
}

}  // namespace
}  // namespace vkt::fusion

// The band limit of the quarter-car inverse: a zero-phase low-pass keeps a wave well below the
// cut-off (amplitude and phase), removes one well above it, and rejects a cut-off outside (0,
// fs/2).
TEST(RoadModels, ZeroPhaseLowPassKeepsLowAndRemovesHighFrequencies) {
  const double fs = 1000, pi = 3.14159265358979323846;
  std::vector<double> low(4000), high(4000);
  for (size_t i = 0; i < low.size(); ++i) {
    low[i] = std::sin(2 * pi * 5.0 * double(i) / fs);
    high[i] = std::sin(2 * pi * 200.0 * double(i) / fs);
  }
  std::vector<double> lo = low, hi = high;
  vkt::fusion::lowpass_zero_phase(lo, fs, 50);
  vkt::fusion::lowpass_zero_phase(hi, fs, 50);
  double err = 0, rms_hi = 0;
  for (size_t i = 1000; i < 3000; ++i) {  // away from the ends
    err = std::max(err, std::fabs(lo[i] - low[i]));
    rms_hi += hi[i] * hi[i];
  }
  EXPECT_LT(err, 1e-3);                       // no delay, no loss at 5 Hz
  EXPECT_LT(std::sqrt(rms_hi / 2000), 1e-4);  // 200 Hz: 8th-order magnitude, ~ -96 dB
  std::vector<double> y(16, 1.0);
  EXPECT_THROW(vkt::fusion::lowpass_zero_phase(y, fs, 0), std::invalid_argument);
  EXPECT_THROW(vkt::fusion::lowpass_zero_phase(y, fs, 500), std::invalid_argument);
}

TEST(SensorFeatures, PsdToDbIsTenLog10WithAFloor) {
  std::vector<float> v{1.0f, 1e-3f, 0.0f, 1e-20f};
  vkt::fusion::psd_to_db(v);
  EXPECT_FLOAT_EQ(v[0], 0.0f);
  EXPECT_NEAR(v[1], -30.0f, 1e-4);
  EXPECT_NEAR(v[2], -140.0f, 1e-3);  // flushed bins and underflow sit on the floor
  EXPECT_NEAR(v[3], -140.0f, 1e-3);
}

TEST(TrainSplit, RunSplitTrainsOnTheStartOfEveryStretch) {
  using vkt::fusion::TrainSplit;
  // Runs: 0 x8, 1 x4, 0 x12, -1 x2, 2 x1, 3 x6, 2 x5.
  std::vector<int32_t> truth;
  for (auto [t, n] :
       std::vector<std::pair<int, int>>{{0, 8}, {1, 4}, {0, 12}, {-1, 2}, {2, 1}, {3, 6}, {2, 5}})
    truth.insert(truth.end(), n, t);
  auto test = vkt::fusion::test_mask_for(truth, 0.25, TrainSplit::Run);
  ASSERT_EQ(test.size(), truth.size());
  // ceil(0.25 n) at the start of each run: 2 of 8, 1 of 4 (+1: at least 2 per terrain), 3 of 12,
  // none of the unknown and the one-patch run, 2 of 6, 2 of 5.
  std::vector<uint8_t> want;
  for (auto [train, n] :
       std::vector<std::pair<int, int>>{{2, 8}, {2, 4}, {3, 12}, {0, 2}, {0, 1}, {2, 6}, {2, 5}})
    for (int j = 0; j < n; ++j) want.push_back(j < train ? 0 : 1);
  EXPECT_EQ(test, want);
  // Runs shorter than 4 still give 1, and a run keeps at least one test patch.
  std::vector<int32_t> short_runs{0, 0, 0, 1, 1, 1, 1, 0, 0, 0};
  auto t2 = vkt::fusion::test_mask_for(short_runs, 0.25, TrainSplit::Run);
  EXPECT_EQ(t2, (std::vector<uint8_t>{0, 1, 1, 0, 0, 1, 1, 0, 1, 1}));
  // The terrain split: the first quarter of each terrain's patches, whatever the runs.
  auto t3 = vkt::fusion::test_mask_for(truth, 0.25, TrainSplit::Terrain);
  size_t asphalt_train = 0;
  for (size_t j = 0; j < truth.size(); ++j)
    if (truth[j] == 0 && !t3[j]) {
      EXPECT_LT(j, 8u);  // all five from the first asphalt run
      ++asphalt_train;
    }
  EXPECT_EQ(asphalt_train, 5u);  // ceil(0.25 * 20)
  EXPECT_THROW(vkt::fusion::test_mask_for(truth, 0.0, TrainSplit::Run), std::invalid_argument);
}

TEST(TrainSplit, TooFewTrainingPatchesGetOneWarningLineNamingTheTerrains) {
  using vkt::fusion::too_few_patches_warning;
  using vkt::fusion::TrainSplit;
  // Runs: asphalt x40, concrete x8, asphalt x40, grass x12, gravel x40, grass x12; gravel in
  // one stretch only.
  std::vector<int32_t> truth;
  for (auto [t, n] :
       std::vector<std::pair<int, int>>{{0, 40}, {1, 8}, {0, 40}, {2, 12}, {3, 40}, {2, 12}})
    truth.insert(truth.end(), n, t);
  auto test = vkt::fusion::test_mask_for(truth, 0.25, TrainSplit::Run);
  // Training patches: asphalt 10 + 10 in 2 stretches, concrete 2 in 1, grass 3 + 3 in 2,
  // gravel 10 in 1.
  std::string w = too_few_patches_warning(truth, test, 10);
  EXPECT_EQ(w,
            "few training patches (concrete 2 in 1 stretch, grass 6 in 2 stretches, gravel 10 in 1 "
            "stretch; want >= 10 in >= 2 stretches each): held-out estimates are uncertain; drive "
            "longer (--minutes) or raise --train-fraction");
  EXPECT_EQ(w.find('\n'), std::string::npos);
  EXPECT_EQ(too_few_patches_warning(truth, test, 2).find("asphalt"), std::string::npos);
  // Enough of every terrain: no warning.
  std::vector<int32_t> many;
  for (int rep = 0; rep < 2; ++rep)
    for (int t = 0; t < 4; ++t) many.insert(many.end(), 40, t);
  EXPECT_EQ(too_few_patches_warning(many, vkt::fusion::test_mask_for(many, 0.25), 10), "");
  EXPECT_THROW(too_few_patches_warning(many, test, 10), std::invalid_argument);
  // A terrain with no training patch at all (one patch at the drive's end): named, one line.
  std::vector<int32_t> tail;
  for (int rep = 0; rep < 2; ++rep)
    for (int t = 0; t < 3; ++t) tail.insert(tail.end(), 40, t);
  tail.push_back(3);
  std::string wt = too_few_patches_warning(tail, vkt::fusion::test_mask_for(tail, 0.25), 10);
  EXPECT_EQ(wt.rfind("few training patches (gravel ", 0), 0u) << wt;
  EXPECT_EQ(wt.find('\n'), std::string::npos);
  // min_patches 0: the stretch condition alone (the guarded choice's, FuseConfig::Guarded).
  EXPECT_EQ(too_few_patches_warning(truth, test, 0).find("grass"), std::string::npos);
  EXPECT_NE(too_few_patches_warning(truth, test, 0).find("gravel 10 in 1 stretch"),
            std::string::npos);
}

TEST(SensorFeatures, BandLimitSetsTheBinsFromNHiToZeroInEveryRow) {
  vkt::spectral::BinGrid grid{0, 3, 0.5};  // 6 bins: lower edges 0, 0.5, ..., 2.5
  std::vector<float> v(12, 1.0f);
  vkt::fusion::band_limit_psd(v, grid, 1.5);
  EXPECT_EQ(v, (std::vector<float>{1, 1, 1, 0, 0, 0, 1, 1, 1, 0, 0, 0}));
  std::vector<float> w(6, 2.0f);
  vkt::fusion::band_limit_psd(w, grid, 0);  // none
  EXPECT_EQ(w, std::vector<float>(6, 2.0f));
}
