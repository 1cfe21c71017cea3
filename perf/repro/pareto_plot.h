// SPDX-License-Identifier: Apache-2.0
// The update rule's robustness-sensitivity plane (seed 002 Fig. 6) as a self-contained SVG:
// every (n, eta) of a Pareto search in grey, its Pareto set in red, the chosen pair ringed in
// blue (`vkterrain classifier update-rule --plot`, the striper experiments' pareto_*.svg).
// Here, not in host/classify, because it is a figure of the experiments, not onboard code.
#pragma once
#include <string>

#include "host/classify/update_rule.h"

namespace vkt::experiments {

std::string pareto_svg(const classify::ParetoSearch& search);

}  // namespace vkt::experiments
