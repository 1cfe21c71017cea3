// SPDX-License-Identifier: Apache-2.0
#include "ros/core/cloud2.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace vkt::ros {
namespace {

struct FieldAt {
  const Cloud2Field* f = nullptr;
  size_t size = 0;
};

bool named(const Cloud2Field& f, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (f.name == n) return true;
  return false;
}

bool integer_type(uint8_t t) { return t >= kInt8 && t <= kUInt32; }

// One field's first element as a double, in the message's byte order.
inline double read_value(const uint8_t* p, uint8_t type, bool big) {
  if (type == kFloat32 && big == (std::endian::native == std::endian::big)) {
    float v;  // the common case (every driver's x, y, z): no swap, no switch
    std::memcpy(&v, p, 4);
    return v;
  }
  uint8_t b[8];
  const size_t n = datatype_size(type);
  std::memcpy(b, p, n);
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + n);
  switch (type) {
    case kInt8: return double(int8_t(b[0]));
    case kUInt8: return double(b[0]);
    case kInt16: {
      int16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case kUInt16: {
      uint16_t v;
      std::memcpy(&v, b, 2);
      return v;
    }
    case kInt32: {
      int32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case kUInt32: {
      uint32_t v;
      std::memcpy(&v, b, 4);
      return v;
    }
    case kFloat32: {
      float v;
      std::memcpy(&v, b, 4);
      return v;
    }
    default: {
      double v;
      std::memcpy(&v, b, 8);
      return v;
    }
  }
}

CloudError fault(CloudFault kind, std::string text) { return {kind, std::move(text)}; }

// Finds x, y, z, intensity and ring and checks each against the point step.
CloudError find_fields(const Cloud2View& c, FieldAt (&at)[5]) {
  for (size_t n = 0; n < c.field_count; ++n) {
    const Cloud2Field& f = c.fields[n];
    int k = named(f, {"x"})                               ? 0
            : named(f, {"y"})                             ? 1
            : named(f, {"z"})                             ? 2
            : named(f, {"intensity", "i", "reflectance"}) ? 3
            : named(f, {"ring"})                          ? 4
                                                          : -1;
    if (k < 0 || at[k].f) continue;  // another field, or a second one of a name: the first counts
    const size_t size = datatype_size(f.datatype);
    if (size == 0)
      return fault(CloudFault::BadField,
                   "field " + f.name + " has an unknown datatype " + std::to_string(f.datatype));
    if (f.count == 0) return fault(CloudFault::BadField, "field " + f.name + " has count 0");
    if (k == 4 && !integer_type(f.datatype))
      return fault(CloudFault::BadField, "field ring is not an integer type");
    if (uint64_t(f.offset) + size > c.point_step)
      return fault(CloudFault::StepTooSmall, "point_step " + std::to_string(c.point_step) +
                                                 " is smaller than the fields (" + f.name + " at " +
                                                 std::to_string(f.offset) + " needs " +
                                                 std::to_string(uint64_t(f.offset) + size) + ")");
    at[k] = {&f, size};
  }
  for (int k = 0; k < 3; ++k)
    if (!at[k].f) return fault(CloudFault::MissingField, std::string("no ") + "xyz"[k] + " field");
  return {};
}

CloudError check_size(const Cloud2View& c) {
  const uint64_t row = uint64_t(c.width) * c.point_step;
  if (c.row_step >= row && uint64_t(c.row_step) * c.height == c.size) return {};
  // The text only on a fault: a good cloud allocates nothing here.
  return fault(CloudFault::SizeMismatch, "width x height " + std::to_string(c.width) + " x " +
                                             std::to_string(c.height) + " at point_step " +
                                             std::to_string(c.point_step) + ", row_step " +
                                             std::to_string(c.row_step) + " and " +
                                             std::to_string(c.size) + " bytes of data disagree");
}

}  // namespace

size_t datatype_size(uint8_t t) {
  switch (t) {
    case kInt8:
    case kUInt8: return 1;
    case kInt16:
    case kUInt16: return 2;
    case kInt32:
    case kUInt32:
    case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

const char* fault_name(CloudFault f) {
  switch (f) {
    case CloudFault::None: return "none";
    case CloudFault::MissingField: return "missing field";
    case CloudFault::BadField: return "bad field";
    case CloudFault::StepTooSmall: return "point step too small";
    case CloudFault::SizeMismatch: return "size mismatch";
    case CloudFault::BadRing: return "bad ring";
    case CloudFault::NoReturns: return "no returns";
  }
  return "?";
}

CloudError cloud2_to_scan(const Cloud2View& c, io::Scan& out) {
  out.points.clear();
  out.ring.clear();
  out.t.clear();
  out.reflectivity.clear();
  out.file_points = out.no_returns = out.invalid = out.rows = out.cols = 0;
  FieldAt at[5];
  if (CloudError e = find_fields(c, at)) return e;
  if (CloudError e = check_size(c)) return e;
  const bool organised = c.height > 1, rings = at[4].f || organised;
  for (uint32_t r = 0; r < c.height; ++r) {
    const uint8_t* row = c.data + size_t(r) * c.row_step;
    for (uint32_t k = 0; k < c.width; ++k) {
      const uint8_t* p = row + size_t(k) * c.point_step;
      auto value = [&](int f) {
        return read_value(p + at[f].f->offset, at[f].f->datatype, c.is_bigendian);
      };
      const float x = float(value(0)), y = float(value(1)), z = float(value(2));
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) ||
          (x == 0 && y == 0 && z == 0)) {
        ++out.no_returns;
        continue;
      }
      const float i = at[3].f ? float(value(3)) : 0.0f;
      if (!std::isfinite(i)) {
        ++out.invalid;
        continue;
      }
      double ring = at[4].f ? value(4) : double(r);
      if (ring < 0 || ring > 65535) {
        out.points.clear();  // left empty, as on any fault
        out.ring.clear();
        return fault(CloudFault::BadRing,
                     "ring " + std::to_string(int64_t(ring)) + " is no beam number (0..65535)");
      }
      out.points.push_back({x, y, z, i});
      if (rings) out.ring.push_back(uint16_t(ring));
    }
  }
  out.file_points = size_t(c.width) * c.height;
  if (organised) {
    out.rows = c.height;
    out.cols = c.width;
  }
  if (out.points.empty())
    return fault(CloudFault::NoReturns,
                 "no returns in " + std::to_string(out.file_points) + " points");
  return {};
}

const Cloud2Field* labelled_fields() {
  static const Cloud2Field fields[kLabelledFieldCount] = {{"x", 0, kFloat32, 1},
                                                          {"y", 4, kFloat32, 1},
                                                          {"z", 8, kFloat32, 1},
                                                          {"intensity", 12, kFloat32, 1},
                                                          {"label", 16, kUInt8, 1}};
  return fields;
}

void labelled_cloud(std::span<const io::Point> points, std::span<const uint8_t> labels,
                    std::vector<uint8_t>& data) {
  static_assert(std::endian::native == std::endian::little, "the labelled cloud is little-endian");
  data.assign(points.size() * kLabelledPointStep, 0);
  for (size_t k = 0; k < points.size(); ++k) {
    uint8_t* p = data.data() + k * kLabelledPointStep;
    std::memcpy(p, &points[k], sizeof(io::Point));
    p[16] = k < labels.size() ? labels[k] : 255;
  }
}

}  // namespace vkt::ros
