// SPDX-License-Identifier: Apache-2.0
#include "host/grid/model_names.h"

namespace vkt::grid {

std::string default_model_name() { return "real"; }

std::vector<std::string> builtin_model_names() { return {"real", "sim"}; }

bool is_builtin_model_name(const std::string& name) {
  for (const auto& n : builtin_model_names())
    if (n == name) return true;
  return false;
}

ClassModel class_model_named(const std::string& name_or_path) {
  const std::string name = name_or_path.empty() ? default_model_name() : name_or_path;
  if (name == "sim") return ClassModel::builtin();
  if (name == "real") return ClassModel::builtin_real();
  return ClassModel::load(name);
}

}  // namespace vkt::grid
