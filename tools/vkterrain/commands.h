// SPDX-License-Identifier: Apache-2.0
// One registration function per command family; main.cpp calls them all. Each lives in the
// file named after its first command: cmd_classify.cpp registers `classify`, cmd_classifier.cpp
// `classifier`, cmd_fusion.cpp `simulate drive` and `fuse`.
#pragma once
#include "tools/vkterrain/cli_common.h"

namespace vkt::cli {

void register_device_commands(CommandGroups& groups);  // devices, selfcheck
void register_grid_commands(
    CommandGroups& groups);  // convert, simulate scan, features cells, train
void register_classify_commands(CommandGroups& groups);  // classify, demo
void register_bench_commands(CommandGroups& groups);     // bench table1, bench quality
void register_spectral_commands(CommandGroups& groups);  // features psd
void register_texture_commands(CommandGroups& groups);   // features glcm
void register_classifier_commands(
    CommandGroups& groups);                             // classifier (pnn, svm, pca), update-rule
void register_striper_commands(CommandGroups& groups);  // simulate striper, striper
void register_fusion_commands(CommandGroups& groups);   // simulate drive, fuse
void register_truth_commands(CommandGroups& groups);    // truth (from per-point labels)
void register_eval_commands(CommandGroups& groups);     // eval (cells and ground points)
void register_bench_scans_commands(CommandGroups& groups);  // bench scans (speed on real scans)

void register_iri_commands(CommandGroups& groups);     // features iri
void register_window_commands(CommandGroups& groups);  // features window
// classifier cv (after the classifier family is registered)
void register_classifier_cv_command(CommandGroups& groups);

}  // namespace vkt::cli
