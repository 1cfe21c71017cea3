// SPDX-License-Identifier: Apache-2.0
// Class models by name, as `vkterrain classify --model` and `vkterrain.TerrainClassifier(model=)`
// take them (one table, so the CLI and Python agree):
//   "real"     the built-in model learned from real labelled scans (ClassModel::builtin_real())
//   "sim"      the simulator's built-in model (ClassModel::builtin(): trained on simulated scans)
//   ""         the default model: default_model_name()
//   otherwise  a path to a model JSON (ClassModel::load; errors name the file)
#pragma once
#include <string>
#include <vector>

#include "host/grid/class_model.h"

namespace vkt::grid {

std::string default_model_name();                // the model "" and an omitted --model mean
std::vector<std::string> builtin_model_names();  // every name that is not a path
bool is_builtin_model_name(const std::string& name);
ClassModel class_model_named(const std::string& name_or_path);

}  // namespace vkt::grid
