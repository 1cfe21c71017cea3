// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the per-point label parsers (.label through the learning map, learning-id
// .npy) must throw std::runtime_error or succeed, never crash. The first byte picks the format.
#include <cstdint>
#include <stdexcept>

#include "host/io/point_labels.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto format =
      data[0] & 1 ? vkt::io::LabelFormat::SemanticKittiLabel : vkt::io::LabelFormat::LearningNpy;
  try {
    auto v = vkt::io::parse_point_labels({data + 1, size - 1}, format, "fuzz", vkt::io::kAnyCount);
    for (uint8_t id : v)
      if (id >= vkt::io::kLearningClasses) __builtin_trap();
  } catch (const std::runtime_error&) {}
  return 0;
}
