// SPDX-License-Identifier: Apache-2.0
#include "host/io/point_cloud.h"

#include <lzf.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "host/io/npy.h"

namespace vkt::io {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool finite(const Point& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) &&
         std::isfinite(p.intensity);
}

// Checks every point; throws on the first non-finite one, or drops and counts them.
void check_points(PointCloud& cloud, const std::string& name, bool drop_invalid, size_t* dropped) {
  size_t bad = 0;
  if (drop_invalid) {
    auto end =
        std::remove_if(cloud.begin(), cloud.end(), [](const Point& p) { return !finite(p); });
    bad = size_t(cloud.end() - end);
    cloud.erase(end, cloud.end());
  } else {
    for (size_t i = 0; i < cloud.size(); ++i) {
      if (!finite(cloud[i])) {
        fail(name, "point " + std::to_string(i) +
                       " has a NaN or infinite value (--drop-invalid skips such points)");
      }
    }
  }
  if (dropped) *dropped = bad;
  if (cloud.empty())
    fail(name, bad ? "no valid points (all " + std::to_string(bad) + " are NaN or infinite)"
                   : "no points");
}

PointCloud parse_kitti(std::span<const uint8_t> f, const std::string& name) {
  if (f.size() % 16 != 0) {
    fail(name, "size " + std::to_string(f.size()) +
                   " bytes is not a multiple of 16 (KITTI .bin holds float32 x, y, z, reflectance; "
                   "truncated?)");
  }
  PointCloud cloud(f.size() / 16);
  if (!cloud.empty()) std::memcpy(cloud.data(), f.data(), f.size());
  return cloud;
}

PointCloud parse_npy_cloud(std::span<const uint8_t> f, const std::string& name) {
  NpyArray a = parse_npy(f, name);
  if (a.dtype != "f4") fail(name, "point array dtype is " + a.dtype + ", expected f4 (float32)");
  if (a.shape.size() != 2 || (a.shape[1] != 3 && a.shape[1] != 4)) {
    std::string s;
    for (size_t d : a.shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
    fail(name, "point array has shape (" + s + "), expected (N, 3) or (N, 4)");
  }
  size_t n = a.shape[0], cols = a.shape[1];
  PointCloud cloud(n);
  const float* v = reinterpret_cast<const float*>(a.bytes.data());
  for (size_t i = 0; i < n; ++i) {
    float tmp[4] = {0, 0, 0, 0};
    std::memcpy(tmp, a.bytes.data() + i * cols * 4, cols * 4);
    cloud[i] = {tmp[0], tmp[1], tmp[2], tmp[3]};
  }
  (void)v;
  return cloud;
}

// ---- PCD ---------------------------------------------------------------------------------

constexpr int kSlots = 7, kExtra = 3;  // x y z intensity | ring t reflectivity

struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  size_t offset = 0;  // byte offset inside one point record (binary)
};

struct PcdHeader {
  std::vector<PcdField> fields;
  size_t width = 0, height = 1, points = 0;
  bool have_points = false, have_width = false;
  std::string data;
  size_t data_start = 0;  // byte offset of the data after the DATA line
  size_t point_bytes = 0;
  // Field index of x, y, z, intensity, then of the extra fields ring, t, reflectivity (-1: none).
  int coord[kSlots] = {-1, -1, -1, -1, -1, -1, -1};
};

// A PCD's points and the extra fields it has (empty where it has not), before any check.
struct RawPcd {
  PointCloud points;
  std::vector<double> extra[kExtra];
  size_t width = 0, height = 1;
};

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

size_t parse_count(const std::string& word, const std::string& name, const std::string& what) {
  size_t v = 0;
  auto [p, ec] = std::from_chars(word.data(), word.data() + word.size(), v);
  if (ec != std::errc() || p != word.data() + word.size()) {
    fail(name, "PCD header: " + what + " '" + word + "' is not a non-negative integer");
  }
  return v;
}

PcdHeader parse_pcd_header(std::span<const uint8_t> f, const std::string& name) {
  PcdHeader h;
  std::vector<size_t> sizes, counts;
  std::vector<char> types;
  size_t pos = 0;
  while (true) {
    if (pos >= f.size()) fail(name, "PCD header ends before its DATA line (truncated?)");
    size_t end = pos;
    while (end < f.size() && f[end] != '\n') ++end;
    std::string line(reinterpret_cast<const char*>(f.data() + pos), end - pos);
    pos = std::min(end + 1, f.size());
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto words = split_words(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& key = words[0];
    std::vector<std::string> args(words.begin() + 1, words.end());
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {
      h.fields.clear();
      for (auto& a : args) h.fields.push_back({a});
    } else if (key == "SIZE") {
      for (auto& a : args) sizes.push_back(parse_count(a, name, "SIZE"));
    } else if (key == "TYPE") {
      for (auto& a : args) {
        if (a.size() != 1 || (a[0] != 'F' && a[0] != 'I' && a[0] != 'U'))
          fail(name, "PCD header: unsupported TYPE '" + a + "'");
        types.push_back(a[0]);
      }
    } else if (key == "COUNT") {
      for (auto& a : args) counts.push_back(parse_count(a, name, "COUNT"));
    } else if (key == "WIDTH" && args.size() == 1) {
      h.width = parse_count(args[0], name, "WIDTH");
      h.have_width = true;
    } else if (key == "HEIGHT" && args.size() == 1) {
      h.height = parse_count(args[0], name, "HEIGHT");
    } else if (key == "VIEWPOINT") {
    } else if (key == "POINTS" && args.size() == 1) {
      h.points = parse_count(args[0], name, "POINTS");
      h.have_points = true;
    } else if (key == "DATA" && args.size() == 1) {
      h.data = args[0];
      h.data_start = pos;
      break;
    } else {
      fail(name, "PCD header: unexpected line '" + line.substr(0, 60) + "'");
    }
  }
  if (h.fields.empty()) fail(name, "PCD header has no FIELDS");
  size_t nf = h.fields.size();
  if (sizes.size() != nf)
    fail(name, "PCD header: SIZE has " + std::to_string(sizes.size()) + " entries for " +
                   std::to_string(nf) + " fields");
  if (types.size() != nf)
    fail(name, "PCD header: TYPE has " + std::to_string(types.size()) + " entries for " +
                   std::to_string(nf) + " fields");
  if (counts.empty()) counts.assign(nf, 1);
  if (counts.size() != nf)
    fail(name, "PCD header: COUNT has " + std::to_string(counts.size()) + " entries for " +
                   std::to_string(nf) + " fields");
  for (size_t i = 0; i < nf; ++i) {
    PcdField& fd = h.fields[i];
    fd.size = int(sizes[i]);
    fd.type = types[i];
    if (counts[i] < 1 || counts[i] > 1 << 20)
      fail(name, "PCD header: bad COUNT " + std::to_string(counts[i]) + " for field " + fd.name);
    fd.count = int(counts[i]);
    bool ok = fd.type == 'F' ? (fd.size == 4 || fd.size == 8)
                             : (fd.size == 1 || fd.size == 2 || fd.size == 4 || fd.size == 8);
    if (!ok)
      fail(name, std::string("PCD header: unsupported TYPE ") + fd.type + " with SIZE " +
                     std::to_string(fd.size) + " for field " + fd.name);
    fd.offset = h.point_bytes;
    h.point_bytes += size_t(fd.size) * size_t(fd.count);
    std::string n = lower(fd.name);
    int slot = n == "x"                                               ? 0
               : n == "y"                                             ? 1
               : n == "z"                                             ? 2
               : (n == "intensity" || n == "i" || n == "reflectance") ? 3
               : n == "ring"                                          ? 4
               : (n == "t" || n == "time")                            ? 5
               : n == "reflectivity"                                  ? 6
                                                                      : -1;
    if (slot >= 0 && h.coord[slot] < 0) h.coord[slot] = int(i);
  }
  for (int k = 0; k < 3; ++k) {
    if (h.coord[k] < 0)
      fail(name, std::string("PCD has no field '") + "xyz"[k] + "' (x, y and z are required)");
  }
  if (!h.have_points) {
    if (!h.have_width) fail(name, "PCD header has neither POINTS nor WIDTH");
    h.points = h.width * h.height;
  }
  if (h.have_width && h.width * h.height != h.points) {
    fail(name, "PCD header: WIDTH x HEIGHT = " + std::to_string(h.width * h.height) +
                   " but POINTS = " + std::to_string(h.points));
  }
  if (h.points > (size_t(1) << 32)) fail(name, "PCD header: too many POINTS");
  return h;
}

double load_scalar(const uint8_t* p, const PcdField& f) {
  switch (f.type) {
    case 'F': {
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    case 'I':
      switch (f.size) {
        case 1: {
          int8_t v;
          std::memcpy(&v, p, 1);
          return v;
        }
        case 2: {
          int16_t v;
          std::memcpy(&v, p, 2);
          return v;
        }
        case 4: {
          int32_t v;
          std::memcpy(&v, p, 4);
          return v;
        }
        default: {
          int64_t v;
          std::memcpy(&v, p, 8);
          return double(v);
        }
      }
    default:
      switch (f.size) {
        case 1: return p[0];
        case 2: {
          uint16_t v;
          std::memcpy(&v, p, 2);
          return v;
        }
        case 4: {
          uint32_t v;
          std::memcpy(&v, p, 4);
          return v;
        }
        default: {
          uint64_t v;
          std::memcpy(&v, p, 8);
          return double(v);
        }
      }
  }
}

// Point records laid out one after another (binary): record i at base + i * stride, field
// k of point i at base + i * stride + offset(k). For the field-after-field layout of
// binary_compressed the caller passes per-field bases instead.
void points_from_records(const PcdHeader& h, RawPcd& raw, const uint8_t* const field_base[kSlots],
                         const size_t field_stride[kSlots]) {
  for (size_t i = 0; i < h.points; ++i) {
    double v[kSlots] = {};
    for (int k = 0; k < kSlots; ++k) {
      if (h.coord[k] < 0) continue;
      v[k] = load_scalar(field_base[k] + i * field_stride[k], h.fields[size_t(h.coord[k])]);
    }
    raw.points[i] = {float(v[0]), float(v[1]), float(v[2]), float(v[3])};
    for (int e = 0; e < kExtra; ++e)
      if (h.coord[4 + e] >= 0) raw.extra[e][i] = v[4 + e];
  }
}

RawPcd parse_pcd(std::span<const uint8_t> f, const std::string& name) {
  PcdHeader h = parse_pcd_header(f, name);
  std::span<const uint8_t> data = f.subspan(h.data_start);
  RawPcd raw;
  raw.width = h.have_width ? h.width : h.points;
  raw.height = h.have_width ? h.height : 1;
  // Called once the data is known to hold the declared points: a header may declare billions of
  // points over a few bytes.
  auto allocate = [&] {
    raw.points.resize(h.points);
    for (int e = 0; e < kExtra; ++e)
      if (h.coord[4 + e] >= 0) raw.extra[e].resize(h.points);
  };
  const uint8_t* base[kSlots] = {};
  size_t stride[kSlots] = {};
  if (h.data == "binary") {
    size_t need = h.points * h.point_bytes;
    if (data.size() < need) {
      fail(name, "truncated PCD binary data: header declares " + std::to_string(h.points) +
                     " points of " + std::to_string(h.point_bytes) + " bytes (" +
                     std::to_string(need) + " bytes), file has " + std::to_string(data.size()));
    }
    allocate();
    for (int k = 0; k < kSlots; ++k) {
      if (h.coord[k] < 0) continue;
      base[k] = data.data() + h.fields[size_t(h.coord[k])].offset;
      stride[k] = h.point_bytes;
    }
    points_from_records(h, raw, base, stride);
  } else if (h.data == "binary_compressed") {
    if (data.size() < 8) fail(name, "truncated PCD binary_compressed data (no size words)");
    uint32_t compressed = 0, raw_size = 0;
    std::memcpy(&compressed, data.data(), 4);
    std::memcpy(&raw_size, data.data() + 4, 4);
    size_t need = h.points * h.point_bytes;
    if (raw_size != need) {
      fail(name, "PCD binary_compressed: uncompressed size " + std::to_string(raw_size) +
                     " disagrees with the header (" + std::to_string(h.points) + " points x " +
                     std::to_string(h.point_bytes) + " bytes = " + std::to_string(need) + ")");
    }
    if (data.size() - 8 < compressed) {
      fail(name, "truncated PCD binary_compressed data: " + std::to_string(compressed) +
                     " compressed bytes declared, " + std::to_string(data.size() - 8) + " present");
    }
    // LZF encodes at most 264 bytes in 3 (a back reference), so a larger claim is corrupt.
    if (need > size_t(compressed) * 88 + 64)
      fail(name, "PCD binary_compressed: " + std::to_string(need) +
                     " uncompressed bytes cannot come from " + std::to_string(compressed) +
                     " LZF bytes (corrupt)");
    allocate();
    std::vector<uint8_t> buffer(need);
    if (need > 0) {
      unsigned got = lzf_decompress(data.data() + 8, compressed, buffer.data(), unsigned(need));
      if (got != need) fail(name, "PCD binary_compressed: corrupt LZF data");
    }
    // Field-after-field: field j occupies points * size * count bytes, in header order.
    size_t field_start = 0;
    std::vector<size_t> starts;
    for (const auto& fd : h.fields) {
      starts.push_back(field_start);
      field_start += h.points * size_t(fd.size) * size_t(fd.count);
    }
    for (int k = 0; k < kSlots; ++k) {
      if (h.coord[k] < 0) continue;
      const PcdField& fd = h.fields[size_t(h.coord[k])];
      base[k] = buffer.data() + starts[size_t(h.coord[k])];
      stride[k] = size_t(fd.size) * size_t(fd.count);
    }
    points_from_records(h, raw, base, stride);
  } else if (h.data == "ascii") {
    size_t values_per_point = 0;
    for (const auto& fd : h.fields) values_per_point += size_t(fd.count);
    if (h.points * values_per_point > data.size() / 2 + 1)  // a value and a separator each
      fail(name, "truncated PCD ascii data: header declares " + std::to_string(h.points) +
                     " points of " + std::to_string(values_per_point) + " values in " +
                     std::to_string(data.size()) + " bytes");
    allocate();
    std::vector<size_t> first_value(h.fields.size());
    for (size_t j = 0, acc = 0; j < h.fields.size(); ++j)
      first_value[j] = acc, acc += size_t(h.fields[j].count);
    const char* p = reinterpret_cast<const char*>(data.data());
    const char* end = p + data.size();
    std::string token;
    std::vector<double> row(values_per_point);
    for (size_t i = 0; i < h.points; ++i) {
      for (size_t v = 0; v < values_per_point; ++v) {
        while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
        if (p >= end) {
          fail(name, "truncated PCD ascii data: header declares " + std::to_string(h.points) +
                         " points, data ends in point " + std::to_string(i));
        }
        const char* s = p;
        while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
        token.assign(s, p);
        std::string t = lower(token);
        if (t == "nan" || t == "-nan")
          row[v] = std::numeric_limits<double>::quiet_NaN();
        else if (t == "inf" || t == "+inf")
          row[v] = std::numeric_limits<double>::infinity();
        else if (t == "-inf")
          row[v] = -std::numeric_limits<double>::infinity();
        else {
          char* stop = nullptr;
          row[v] = std::strtod(token.c_str(), &stop);
          if (stop != token.c_str() + token.size()) {
            fail(name, "PCD ascii: point " + std::to_string(i) + " has a bad number '" +
                           token.substr(0, 30) + "'");
          }
        }
      }
      float out[4] = {0, 0, 0, 0};
      for (int k = 0; k < 4; ++k) {
        if (h.coord[k] >= 0) out[k] = float(row[first_value[size_t(h.coord[k])]]);
      }
      raw.points[i] = {out[0], out[1], out[2], out[3]};
      for (int e = 0; e < kExtra; ++e)
        if (h.coord[4 + e] >= 0) raw.extra[e][i] = row[first_value[size_t(h.coord[4 + e])]];
    }
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p != end)
      fail(name, "PCD ascii: more data than the header's " + std::to_string(h.points) + " points");
  } else {
    fail(name, "PCD DATA '" + h.data + "' is not ascii, binary or binary_compressed");
  }
  return raw;
}

// ---- scans (read_scan): no-returns, extra fields, organised layouts -------------------------

// An organised cloud's rows are its beams: more rows than any lidar has beams is another layout
// (an image, or a cloud stored transposed).
constexpr size_t kMaxBeams = 1024;

RawPcd parse_npy_scan(std::span<const uint8_t> f, const std::string& name) {
  NpyArray a = parse_npy(f, name);
  if (a.dtype != "f4") fail(name, "point array dtype is " + a.dtype + ", expected f4 (float32)");
  const size_t dims = a.shape.size(), cols = dims ? a.shape.back() : 0;
  if ((dims != 2 && dims != 3) || (cols != 3 && cols != 4)) {
    std::string s;
    for (size_t d : a.shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
    fail(name, "point array has shape (" + s +
                   "), expected (N, 3), (N, 4) or organised (rows, columns, 3 or 4)");
  }
  RawPcd raw;
  raw.height = dims == 3 ? a.shape[0] : 1;
  raw.width = dims == 3 ? a.shape[1] : a.shape[0];
  raw.points.resize(raw.width * raw.height);
  for (size_t i = 0; i < raw.points.size(); ++i) {
    float v[4] = {0, 0, 0, 0};
    std::memcpy(v, a.bytes.data() + i * cols * 4, cols * 4);
    raw.points[i] = {v[0], v[1], v[2], v[3]};
  }
  return raw;
}

RawPcd parse_raw(std::span<const uint8_t> file, CloudFormat format, const std::string& name) {
  switch (format) {
    case CloudFormat::Pcd: return parse_pcd(file, name);
    case CloudFormat::Npy: return parse_npy_scan(file, name);
    default: {
      RawPcd raw;
      raw.points = parse_kitti(file, name);
      raw.width = raw.points.size();
      return raw;
    }
  }
}

bool no_return(const Point& p) {
  bool origin = p.x == 0.0f && p.y == 0.0f && p.z == 0.0f;
  return origin || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
}

uint16_t ring_id(double v, size_t i, const std::string& name) {
  if (!(v >= 0 && v <= 65535 && v == std::floor(v)))
    fail(name, "point " + std::to_string(i) + " has ring " + std::to_string(v) +
                   ", not a beam number in 0..65535");
  return uint16_t(v);
}

// The point's values that must be finite besides x, y, z: intensity and the extra fields.
bool fields_finite(const RawPcd& raw, size_t i) {
  if (!std::isfinite(raw.points[i].intensity)) return false;
  for (const auto& e : raw.extra)
    if (!e.empty() && !std::isfinite(e[i])) return false;
  return true;
}

void check_layout(const RawPcd& raw, const std::string& name) {
  if (raw.points.empty()) fail(name, "no points");
  if (raw.height > kMaxBeams) {
    fail(name, "organised cloud of " + std::to_string(raw.height) + " rows x " +
                   std::to_string(raw.width) + " columns: the rows are beams, at most " +
                   std::to_string(kMaxBeams) + " (stored transposed?)");
  }
}

Scan scan_from_raw(const RawPcd& raw, const std::string& name, bool drop_invalid) {
  check_layout(raw, name);
  Scan scan;
  scan.file_points = raw.points.size();
  if (raw.height > 1) scan.rows = raw.height, scan.cols = raw.width;
  const bool ring_field = !raw.extra[0].empty(), rows_as_rings = !ring_field && raw.height > 1;
  for (size_t i = 0; i < raw.points.size(); ++i) {
    if (no_return(raw.points[i])) {
      ++scan.no_returns;
      continue;
    }
    if (!fields_finite(raw, i)) {
      if (!drop_invalid)
        fail(name, "point " + std::to_string(i) +
                       " has a NaN or infinite intensity, t or reflectivity (--drop-invalid "
                       "skips such points)");
      ++scan.invalid;
      continue;
    }
    scan.points.push_back(raw.points[i]);
    if (ring_field) scan.ring.push_back(ring_id(raw.extra[0][i], i, name));
    if (rows_as_rings) scan.ring.push_back(uint16_t(i / raw.width));
    if (!raw.extra[1].empty()) scan.t.push_back(raw.extra[1][i]);
    if (!raw.extra[2].empty()) scan.reflectivity.push_back(float(raw.extra[2][i]));
  }
  if (scan.points.empty()) {
    fail(name, "no returns: all " + std::to_string(scan.file_points) +
                   " points are no-returns ((0, 0, 0) or NaN) or invalid");
  }
  return scan;
}

// One PCD field to write: F4 (float), F8 (double) or U2 (uint16), value i from `value`.
struct PcdColumn {
  const char* name;
  char type;
  int size;
  std::function<double(size_t)> value;
};

std::string pcd_header(size_t n, const std::vector<PcdColumn>& cols, const char* data) {
  std::string names, sizes, types, counts;
  for (const PcdColumn& c : cols) {
    names += std::string(" ") + c.name;
    sizes += " " + std::to_string(c.size);
    types += std::string(" ") + c.type;
    counts += " 1";
  }
  return "# .PCD v0.7 - Point Cloud Data file format (written by vkterrain)\nVERSION 0.7\n"
         "FIELDS" +
         names + "\nSIZE" + sizes + "\nTYPE" + types + "\nCOUNT" + counts + "\nWIDTH " +
         std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(n) +
         "\nDATA " + data + "\n";
}

void append_value(std::vector<uint8_t>& out, const PcdColumn& c, double v) {
  uint8_t b[8];
  if (c.type == 'F' && c.size == 4) {
    float f = float(v);
    std::memcpy(b, &f, 4);
  } else if (c.type == 'F') {
    std::memcpy(b, &v, 8);
  } else {
    uint16_t u = uint16_t(v);
    std::memcpy(b, &u, 2);
  }
  out.insert(out.end(), b, b + c.size);
}

std::string ascii_value(const PcdColumn& c, double v) {
  char buf[40];
  if (c.type == 'U')
    std::snprintf(buf, sizeof buf, "%u", unsigned(v));
  else
    std::snprintf(buf, sizeof buf, c.size == 4 ? "%.9g" : "%.17g",
                  c.size == 4 ? double(float(v)) : v);
  return buf;
}

std::vector<uint8_t> pcd_bytes(const std::string& path, size_t n,
                               const std::vector<PcdColumn>& cols, PcdEncoding encoding) {
  std::vector<uint8_t> out;
  auto put = [&](const std::string& text) { out.insert(out.end(), text.begin(), text.end()); };
  if (encoding == PcdEncoding::Ascii) {
    put(pcd_header(n, cols, "ascii"));
    for (size_t i = 0; i < n; ++i) {
      std::string line;
      for (size_t k = 0; k < cols.size(); ++k)
        line += (k ? " " : "") + ascii_value(cols[k], cols[k].value(i));
      put(line + "\n");
    }
  } else if (encoding == PcdEncoding::Binary) {
    put(pcd_header(n, cols, "binary"));
    for (size_t i = 0; i < n; ++i)
      for (const PcdColumn& c : cols) append_value(out, c, c.value(i));
  } else {  // field after field, LZF-compressed, as PCL writes binary_compressed
    put(pcd_header(n, cols, "binary_compressed"));
    std::vector<uint8_t> soa;
    for (const PcdColumn& c : cols)
      for (size_t i = 0; i < n; ++i) append_value(soa, c, c.value(i));
    uint32_t raw = uint32_t(soa.size());
    std::vector<uint8_t> packed(raw + raw / 16 + 64);
    uint32_t compressed =
        raw ? lzf_compress(soa.data(), raw, packed.data(), unsigned(packed.size())) : 0;
    if (raw && compressed == 0) fail(path, "LZF compression failed");
    uint8_t words[8];
    std::memcpy(words, &compressed, 4);
    std::memcpy(words + 4, &raw, 4);
    out.insert(out.end(), words, words + 8);
    out.insert(out.end(), packed.begin(), packed.begin() + compressed);
  }
  return out;
}

std::vector<PcdColumn> point_columns(const PointCloud& c) {
  return {{"x", 'F', 4, [&c](size_t i) { return double(c[i].x); }},
          {"y", 'F', 4, [&c](size_t i) { return double(c[i].y); }},
          {"z", 'F', 4, [&c](size_t i) { return double(c[i].z); }},
          {"intensity", 'F', 4, [&c](size_t i) { return double(c[i].intensity); }}};
}

}  // namespace

CloudFormat cloud_format_for(const std::string& path) {
  std::string p = lower(path);
  auto ends = [&](const char* e) {
    return p.size() >= std::strlen(e) &&
           p.compare(p.size() - std::strlen(e), std::string::npos, e) == 0;
  };
  if (ends(".bin")) return CloudFormat::KittiBin;
  if (ends(".pcd")) return CloudFormat::Pcd;
  if (ends(".npy")) return CloudFormat::Npy;
  fail(path, "unknown point-cloud extension (expected .bin, .pcd or .npy)");
}

PointCloud parse_point_cloud(std::span<const uint8_t> file, CloudFormat format,
                             const std::string& name, bool drop_invalid, size_t* dropped) {
  PointCloud cloud;
  switch (format) {
    case CloudFormat::KittiBin: cloud = parse_kitti(file, name); break;
    case CloudFormat::Pcd: cloud = parse_pcd(file, name).points; break;
    case CloudFormat::Npy: cloud = parse_npy_cloud(file, name); break;
  }
  check_points(cloud, name, drop_invalid, dropped);
  return cloud;
}

PointCloud read_point_cloud(const std::string& path, bool drop_invalid, size_t* dropped) {
  CloudFormat format = cloud_format_for(path);
  return parse_point_cloud(read_file_bytes(path), format, path, drop_invalid, dropped);
}

PointCloud read_point_cloud(const std::string& path, bool drop_invalid) {
  return read_point_cloud(path, drop_invalid, nullptr);
}

Scan parse_scan(std::span<const uint8_t> file, CloudFormat format, const std::string& name,
                bool drop_invalid) {
  return scan_from_raw(parse_raw(file, format, name), name, drop_invalid);
}

Scan read_scan(const std::string& path, bool drop_invalid) {
  CloudFormat format = cloud_format_for(path);
  return parse_scan(read_file_bytes(path), format, path, drop_invalid);
}

void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding) {
  write_file_bytes(path, pcd_bytes(path, cloud.size(), point_columns(cloud), encoding));
}

void write_point_cloud(const std::string& path, const PointCloud& cloud) {
  switch (cloud_format_for(path)) {
    case CloudFormat::KittiBin:
      write_file_bytes(path,
                       std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(cloud.data()),
                                                cloud.size() * sizeof(Point)));
      break;
    case CloudFormat::Pcd: write_pcd(path, cloud, PcdEncoding::Binary); break;
    case CloudFormat::Npy: {
      std::span<const float> flat(reinterpret_cast<const float*>(cloud.data()), cloud.size() * 4);
      write_npy<float>(path, flat, {cloud.size(), 4});
      break;
    }
  }
}

void write_scan(const std::string& path, const Scan& scan, PcdEncoding encoding) {
  if (cloud_format_for(path) != CloudFormat::Pcd) return write_point_cloud(path, scan.points);
  std::vector<PcdColumn> cols = point_columns(scan.points);
  const size_t n = scan.points.size();
  if (scan.ring.size() == n)
    cols.push_back({"ring", 'U', 2, [&scan](size_t i) { return double(scan.ring[i]); }});
  if (scan.t.size() == n) cols.push_back({"t", 'F', 8, [&scan](size_t i) { return scan.t[i]; }});
  if (scan.reflectivity.size() == n) {
    cols.push_back(
        {"reflectivity", 'F', 4, [&scan](size_t i) { return double(scan.reflectivity[i]); }});
  }
  write_file_bytes(path, pcd_bytes(path, n, cols, encoding));
}

}  // namespace vkt::io
