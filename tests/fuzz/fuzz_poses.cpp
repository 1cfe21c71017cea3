// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the pose readers of a drive (host/io/sequence.h: a poses file, calib.txt's
// Tr: line) must throw std::runtime_error or succeed, never crash; every pose they return is
// rigid. The first byte picks the format.
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "host/io/sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (data[0] & 1) {
      for (const auto& p : vkt::io::parse_poses(text, "fuzz"))
        if (!vkt::io::rigid_error(p).empty()) __builtin_trap();
    } else if (!vkt::io::rigid_error(vkt::io::parse_calib_tr(text, "fuzz")).empty()) {
      __builtin_trap();
    }
  } catch (const std::runtime_error&) {}
  return 0;
}
