// SPDX-License-Identifier: Apache-2.0
#include "host/fusion/sensors.h"

namespace vkt::fusion {

ChainMrf sensor_chain(const std::array<PatchLabels, kSensorCount>& labels,
                      const ChainWeights& weight, const ChainCosts& cost, ChainMrf::Start start) {
  ChainMrf mrf;
  mrf.others.resize(kSensorCount - 1);
  mrf.cost.resize(kSensorCount);
  for (int s = 0; s < kSensorCount; ++s) {
    const int node = kSensors[s].chain_node;
    (node == 0 ? mrf.forward : mrf.others[node - 1]) = scaled(labels[s], weight[s]);
    mrf.cost[node] = cost[s];
  }
  mrf.start = start;
  return mrf;
}

}  // namespace vkt::fusion
