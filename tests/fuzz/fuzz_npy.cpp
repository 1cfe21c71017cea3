// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the .npy parser must throw std::runtime_error or succeed, never crash.
#include <cstdint>
#include <stdexcept>

#include "host/io/npy.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto a = vkt::io::parse_npy({data, size}, "fuzz.npy");
    (void)a.count();
  } catch (const std::runtime_error&) {}
  return 0;
}
