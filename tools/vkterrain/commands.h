// One registration function per capability; main.cpp calls them all. Each lives in
// tools/vkterrain/cmd_<capability>.cpp beside the code it drives in host/<capability>/.
#pragma once
#include "tools/vkterrain/cli_common.h"

namespace vkt::cli {

void register_device_commands(CommandGroups& groups);  // devices, selfcheck
void register_grid_commands(
    CommandGroups& groups);                         // convert, simulate scan, features cells, train
void register_mrf_commands(CommandGroups& groups);  // classify, eval, demo, bench table1
void register_spectral_commands(CommandGroups& groups);  // features psd
void register_texture_commands(CommandGroups& groups);   // features glcm
void register_classify_commands(
    CommandGroups& groups);  // classifier commands (pnn, svm, pca, update rule)
void register_striper_commands(CommandGroups& groups);  // simulate striper, striper
void register_fusion_commands(CommandGroups& groups);   // simulate drive, fuse

}  // namespace vkt::cli
