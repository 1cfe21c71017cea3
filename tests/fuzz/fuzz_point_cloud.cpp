// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the KITTI .bin, PCD and .npy point-cloud parsers (the first byte picks the
// format and drop_invalid) must throw std::runtime_error or succeed, never crash.
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "host/io/point_cloud.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  using vkt::io::CloudFormat;
  const CloudFormat formats[3] = {CloudFormat::KittiBin, CloudFormat::Pcd, CloudFormat::Npy};
  CloudFormat format = formats[data[0] % 3];
  bool drop = (data[0] & 4) != 0;
  try {
    size_t dropped = 0;
    auto cloud = vkt::io::parse_point_cloud({data + 1, size - 1}, format, "fuzz", drop, &dropped);
    if (cloud.empty()) __builtin_trap();  // zero points must be an error
    for (const auto& p : cloud)
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
  } catch (const std::runtime_error&) {}
  return 0;
}
