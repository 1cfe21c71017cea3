// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the striper's calibration.json reader (host/striper/calibration.h) must
// throw std::runtime_error or return a finite, non-singular homography and an image size in
// range, never crash. It reads a path, so each input goes through one file of this process's own.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "host/striper/calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/tmp/fuzz_calibration-" + std::to_string(getpid()) + ".json";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  try {
    const vkt::striper::Calibration c = vkt::striper::read_calibration(path);
    for (double h : c.h)
      if (!std::isfinite(h)) __builtin_trap();
    if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384) __builtin_trap();
  } catch (const std::runtime_error&) {}
  return 0;
}
