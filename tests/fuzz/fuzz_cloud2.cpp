// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: the PointCloud2 reader (ros/core/cloud2.h) on any layout and bytes must
// read the cloud or return a CloudError, never crash or read outside the data. The input's first
// bytes are the layout (height, width, point_step, row_step as uint16, a byte order flag, up to
// eight fields of name id, offset, datatype, count), the rest the data.
#include <cstdint>
#include <cstring>
#include <vector>

#include "ros/core/cloud2.h"

namespace {

struct Reader {
  const uint8_t* p;
  size_t n;
  uint16_t u16() {
    uint16_t v = 0;
    if (n >= 2) std::memcpy(&v, p, 2), p += 2, n -= 2;
    return v;
  }
  uint8_t u8() {
    if (!n) return 0;
    --n;
    return *p++;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* names[] = {"x", "y", "z", "intensity", "ring", "i", "t", "reflectance"};
  Reader r{data, size};
  vkt::ros::Cloud2View v;
  v.height = r.u16() % 64;
  v.width = r.u16();
  v.point_step = r.u16() % 128;
  v.row_step = r.u16();
  v.is_bigendian = r.u8() & 1;
  std::vector<vkt::ros::Cloud2Field> fields(r.u8() % 9);
  for (auto& f : fields) {
    f.name = names[r.u8() % 8];
    f.offset = r.u8();
    f.datatype = r.u8() % 10;
    f.count = r.u8() % 3;
  }
  v.fields = fields.data();
  v.field_count = fields.size();
  v.data = r.p;
  v.size = r.n;
  vkt::io::Scan scan;
  vkt::ros::CloudError e = vkt::ros::cloud2_to_scan(v, scan);
  if (!e && scan.points.empty()) __builtin_trap();  // success means points
  return 0;
}
