// SPDX-License-Identifier: Apache-2.0
#include "host/io/point_labels.h"

#include <array>
#include <cctype>
#include <cstring>
#include <stdexcept>

#include "host/io/npy.h"

namespace vkt::io {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

// SemanticKITTI's learning_map (semantic-kitti.yaml), raw id -> learning id.
struct RawToLearning {
  uint16_t raw;
  uint8_t learning;
};
constexpr std::array<RawToLearning, 34> kLearningMap = {{
    {0, 0},   {1, 0},   {10, 1},  {11, 2},  {13, 5},  {15, 3},  {16, 5},  {18, 4},  {20, 5},
    {30, 6},  {31, 7},  {32, 8},  {40, 9},  {44, 10}, {48, 11}, {49, 12}, {50, 13}, {51, 14},
    {52, 0},  {60, 9},  {70, 15}, {71, 16}, {72, 17}, {80, 18}, {81, 19}, {99, 0},  {252, 1},
    {253, 7}, {254, 6}, {255, 8}, {256, 5}, {257, 5}, {258, 4}, {259, 5},
}};

void check_count(const std::string& name, size_t got, size_t expected) {
  if (expected != kAnyCount && got != expected) {
    fail(name, std::to_string(got) + " labels for a scan of " + std::to_string(expected) +
                   " points (labels and points must correspond one to one)");
  }
}

std::vector<uint8_t> parse_label(std::span<const uint8_t> f, const std::string& name,
                                 size_t expected) {
  if (f.size() % 4 != 0) {
    fail(name, "size " + std::to_string(f.size()) +
                   " bytes is not a multiple of 4 (a .label holds one uint32 per point; "
                   "truncated?)");
  }
  const size_t n = f.size() / 4;
  check_count(name, n, expected);
  std::vector<uint8_t> out(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t raw = uint32_t(f[4 * i]) | uint32_t(f[4 * i + 1]) << 8;  // low 16 bits
    const int id = learning_id_from_raw(raw);
    if (id < 0) {
      fail(name, "point " + std::to_string(i) + ": semantic id " + std::to_string(raw) +
                     " is not in the SemanticKITTI learning map");
    }
    out[i] = uint8_t(id);
  }
  return out;
}

std::vector<uint8_t> parse_npy_labels(std::span<const uint8_t> f, const std::string& name,
                                      size_t expected) {
  NpyArray a = parse_npy(f, name);
  const bool column = a.shape.size() == 2 && a.shape[1] == 1;
  if (a.shape.size() != 1 && !column) {
    std::string s;
    for (size_t d : a.shape) s += (s.empty() ? "" : ", ") + std::to_string(d);
    fail(name, "shape (" + s + ") is not (N) or (N, 1) learning ids");
  }
  if (a.dtype != "i4" && a.dtype != "u1")
    fail(name, "dtype " + a.dtype + " is not int32 or uint8 learning ids");
  const size_t n = a.count();
  check_count(name, n, expected);
  std::vector<uint8_t> out(n);
  for (size_t i = 0; i < n; ++i) {
    int32_t v = 0;
    if (a.dtype == "u1") {
      v = a.bytes[i];
    } else {
      std::memcpy(&v, a.bytes.data() + 4 * i, 4);  // little-endian, as npy.h guarantees
    }
    if (v < 0 || v >= kLearningClasses) {
      fail(name, "point " + std::to_string(i) + ": learning id " + std::to_string(v) +
                     " is not 0..19 (raw SemanticKITTI ids belong in a .label file)");
    }
    out[i] = uint8_t(v);
  }
  return out;
}

}  // namespace

const char* learning_class_name(int id) {
  static const char* names[kLearningClasses] = {
      "unlabeled", "car",          "bicycle", "motorcycle", "truck",    "other-vehicle", "person",
      "bicyclist", "motorcyclist", "road",    "parking",    "sidewalk", "other-ground",  "building",
      "fence",     "vegetation",   "trunk",   "terrain",    "pole",     "traffic-sign"};
  return id >= 0 && id < kLearningClasses ? names[id] : "?";
}

int learning_id_from_raw(uint32_t raw) {
  for (const auto& e : kLearningMap)
    if (e.raw == raw) return e.learning;
  return -1;
}

LabelFormat label_format_for(const std::string& path) {
  auto dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".label") return LabelFormat::SemanticKittiLabel;
  if (ext == ".npy") return LabelFormat::LearningNpy;
  fail(path, "unknown label format (expected .label or .npy)");
}

std::vector<uint8_t> parse_point_labels(std::span<const uint8_t> file, LabelFormat format,
                                        const std::string& name, size_t expected_points) {
  return format == LabelFormat::SemanticKittiLabel ? parse_label(file, name, expected_points)
                                                   : parse_npy_labels(file, name, expected_points);
}

std::vector<uint8_t> read_point_labels(const std::string& path, size_t expected_points) {
  LabelFormat format = label_format_for(path);
  std::vector<uint8_t> bytes = read_file_bytes(path);
  return parse_point_labels(bytes, format, path, expected_points);
}

}  // namespace vkt::io
