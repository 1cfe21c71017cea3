// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: PNG and PGM parsing must throw std::runtime_error or succeed, never crash.
#include <cstdint>
#include <stdexcept>

#include "host/io/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    auto img = vkt::io::parse_gray_image({data, size}, "fuzz.img");
    if (img.pixels.size() != size_t(img.width) * size_t(img.height)) __builtin_trap();
  } catch (const std::runtime_error&) {}
  return 0;
}
