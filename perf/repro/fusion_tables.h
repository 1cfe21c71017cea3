// SPDX-License-Identifier: Apache-2.0
// Pipeline B's evaluation record (`vkterrain fuse`, host/fusion/README.md): what run_fusion
// (host/fusion/pipeline.h, onboard) gives, written as 001 Table 1 (table.md), fusion.json, the
// label and confidence arrays and the strip picture. Experiment code: the vehicle needs the
// trained models and the fused labels, not these tables.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "host/fusion/pipeline.h"
#include "host/eval/fusion_choice.h"

namespace vkt::fusion {

// fusion.json's body: per sensor and fused / vote, per-terrain recall on the test patches and
// their mean; the SVMs' C, gamma, CV scores, weights; the fusion weights' CV choice, every
// choice rule's outcome (`rules`, eval::compare_choice_rules) and the warnings; the MRF's sweeps
// and energies; times.
nlohmann::json fusion_report(const FuseResult& result,
                             const std::vector<eval::ChoiceRuleOutcome>& rules);
// 001 Table 1's layout: one row per sensor, the vote, the fused labels; percent per terrain.
std::string fusion_table_markdown(const FuseResult& result);
// A picture along the drive: one row of cells per patch for the truth, each sensor, the fused
// labels (asphalt dark grey, concrete light grey, grass green, gravel brown, none black);
// training patches marked by a white tick under the truth row.
void write_strip_png(const FuseResult& result, const std::string& path, int cell = 4);

// `vkterrain fuse`'s outputs in `out` (created): table.md, fusion.json (fusion_report plus the
// run's settings, `drive`), labels.npy ((sensors + 2) x patches int32: truth, each sensor of
// kSensors in its order (accelerometer, camera, lrf1, lrf2), fused; -1 = none), confidence.npy
// (sensors x patches float32), strip.png. Returns fusion.json's object.
nlohmann::json write_fuse_outputs(const FuseResult& result,
                                  const std::vector<eval::ChoiceRuleOutcome>& rules,
                                  const FuseConfig& config, const std::string& drive,
                                  const std::string& out);

}  // namespace vkt::fusion
