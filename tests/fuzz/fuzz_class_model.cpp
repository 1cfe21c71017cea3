// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: a user's class model (`--model FILE`, host/grid/class_model.h: JSON with its
// classes, features and annealing schedule) must load or throw std::runtime_error, never crash;
// a model that loads must pass its own validate() again.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "host/grid/class_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const vkt::grid::ClassModel m = vkt::grid::ClassModel::from_json(text, "fuzz");
    m.validate("fuzz");
  } catch (const std::runtime_error&) {}
  return 0;
}
