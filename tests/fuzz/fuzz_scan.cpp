// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: read_scan's parsers (issue 28 item 4: no-returns, the PCD fields ring, t and
// reflectivity, organised PCD and .npy layouts); the first byte picks the format and
// drop_invalid. They must throw std::runtime_error or give a scan whose counts add up.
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
    vkt::io::Scan s = vkt::io::parse_scan({data + 1, size - 1}, format, "fuzz", drop);
    const size_t n = s.points.size();
    if (n == 0 || n + s.no_returns + s.invalid != s.file_points) __builtin_trap();
    if ((!s.ring.empty() && s.ring.size() != n) || (!s.t.empty() && s.t.size() != n) ||
        (!s.reflectivity.empty() && s.reflectivity.size() != n))
      __builtin_trap();
    for (const auto& p : s.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) __builtin_trap();
      if (p.x == 0 && p.y == 0 && p.z == 0) __builtin_trap();  // a no-return kept
    }
  } catch (const std::runtime_error&) {}
  return 0;
}
