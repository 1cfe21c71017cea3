// SPDX-License-Identifier: Apache-2.0
// Pipeline B's sensor table (host/fusion/sensors.h) and the chain MRF over any number of nodes.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "host/fusion/pipeline.h"
#include "host/fusion/sensors.h"

namespace vkt::fusion {
namespace {

PatchLabels constant(size_t n, int32_t label, float confidence) {
  return PatchLabels{std::vector<int32_t>(n, label), std::vector<float>(n, confidence)};
}

TEST(SensorTable, OneRowPerSensorWithUniqueNamesAndChainNodes) {
  std::set<std::string> keys, cli;
  std::set<int> nodes;
  for (const SensorSpec& s : kSensors) {
    keys.insert(s.key);
    cli.insert(s.cli);
    nodes.insert(s.chain_node);
    ASSERT_NE(s.features, nullptr) << s.key;
    EXPECT_NE(s.features->drive, nullptr) << s.key;
    EXPECT_NE(s.features->patch_stage, nullptr) << s.key;
  }
  EXPECT_EQ(keys.size(), size_t(kSensorCount));
  EXPECT_EQ(cli.size(), size_t(kSensorCount));
  EXPECT_EQ(nodes.size(), size_t(kSensorCount));
  EXPECT_EQ(sensor_index("camera"), kCamera);
  EXPECT_EQ(sensor_index("radar"), -1);
  EXPECT_STREQ(sensor_key(kLrfDown), "lrf2");
  EXPECT_EQ(FuseConfig{}.pca, default_pca());
  EXPECT_EQ(default_pca()[kAccelerometer], 28u);  // 001 Sec. 4.3
  EXPECT_EQ(default_pca()[kCamera], 75u);
}

// Each sensor at its node of the chain with its weights and costs; 001's chain: y = LRF1
// (forward), then u = camera, w = accelerometer, v = LRF2.
TEST(SensorTable, ChainPutsEverySensorAtItsNodeWithItsWeightsAndCosts) {
  std::array<PatchLabels, kSensorCount> labels;
  ChainWeights w;
  ChainCosts cost;
  for (int s = 0; s < kSensorCount; ++s) {
    labels[s] = constant(5, s % kTerrainCount, 0.5f);
    w[s].fill(double(s + 1));
    cost[s].assign(16, double(s));
  }
  ChainMrf m = sensor_chain(labels, w, cost, ChainMrf::Start::Unary);
  ASSERT_EQ(m.others.size(), size_t(kSensorCount - 1));
  ASSERT_EQ(m.cost.size(), size_t(kSensorCount));
  EXPECT_EQ(m.start, ChainMrf::Start::Unary);
  for (int s = 0; s < kSensorCount; ++s) {
    const int node = kSensors[s].chain_node;
    const PatchLabels& p = node == 0 ? m.forward : m.others[node - 1];
    EXPECT_EQ(p.label, labels[s].label) << node;
    EXPECT_FLOAT_EQ(p.confidence[0], 0.5f * float(s + 1)) << node;
    EXPECT_EQ(m.cost[node], cost[s]) << node;
  }
  const int order[] = {kLrfForward, kCamera, kAccelerometer, kLrfDown};  // 001 Fig. 4
  for (int node = 0; node < 4; ++node) EXPECT_EQ(kSensors[order[node]].chain_node, node);
}

// Any number of observation nodes: none (the forward node alone), or five that outvote it.
TEST(ChainMrf, AnyNumberOfObservationNodes) {
  const size_t n = 6;
  ChainMrf alone;
  alone.forward = constant(n, 3, 0.7f);
  EXPECT_EQ(chain_mrf_icm(alone).labels, std::vector<int32_t>(n, 3));
  EXPECT_EQ(chain_mrf_exact(alone).labels, std::vector<int32_t>(n, 3));
  ChainMrf many = alone;
  many.others.assign(5, constant(n, 1, 0.4f));
  many.start = ChainMrf::Start::Unary;
  EXPECT_EQ(chain_mrf_icm(many).labels, std::vector<int32_t>(n, 1));
  EXPECT_EQ(chain_mrf_exact(many).labels, std::vector<int32_t>(n, 1));
  // Five nodes against y on every patch: 5 x 0.4 for x = y, 0.7 for x = 1.
  EXPECT_NEAR(chain_mrf_energy(many, std::vector<int32_t>(n, 3)), n * 2.0, 1e-6);
  EXPECT_NEAR(chain_mrf_energy(many, std::vector<int32_t>(n, 1)), n * 0.7, 1e-6);
  many.cost.assign(3, {});  // one cost table per node, or none at all
  EXPECT_THROW(chain_mrf_icm(many), std::invalid_argument);
  many.cost.assign(6, {});
  EXPECT_EQ(chain_mrf_icm(many).labels, std::vector<int32_t>(n, 1));
}

}  // namespace
}  // namespace vkt::fusion
