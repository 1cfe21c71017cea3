// SPDX-License-Identifier: Apache-2.0
// Per-point semantic labels of SemanticKITTI scans, read as the dataset's *learning ids* 0..19:
//   0 unlabeled, 1 car, 2 bicycle, 3 motorcycle, 4 truck, 5 other-vehicle, 6 person,
//   7 bicyclist, 8 motorcyclist, 9 road, 10 parking, 11 sidewalk, 12 other-ground, 13 building,
//   14 fence, 15 vegetation, 16 trunk, 17 terrain, 18 pole, 19 traffic-sign.
// Formats, chosen by extension:
//   .label  SemanticKITTI: one little-endian uint32 per point, the low 16 bits the raw semantic
//           id (40 road, 72 terrain, 252 moving-car, ...), the high 16 bits the instance id.
//           Raw ids go through the dataset's published learning map (semantic-kitti.yaml,
//           `learning_map`: moving classes merge with their static class, lane-marking with road,
//           outlier / other-structure / other-object become unlabeled).
//   .npy    learning ids already mapped: a 1-D (N) or (N, 1) array of int32 or uint8.
// Faults throw std::runtime_error "<path>: <what is wrong>": unknown extension, truncated file,
// a label count that differs from the point count, a raw id outside the learning map, a
// learning id outside 0..19, a wrong dtype or shape.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vkt::io {

constexpr int kLearningClasses = 20;
const char* learning_class_name(int id);  // "unlabeled", "car", ... ("?" outside 0..19)
// The learning id of a raw SemanticKITTI semantic id (low 16 bits of a .label word); -1 when the
// learning map has no entry for it.
int learning_id_from_raw(uint32_t raw_semantic);

enum class LabelFormat { SemanticKittiLabel, LearningNpy };
LabelFormat label_format_for(const std::string& path);  // .label, .npy; throws otherwise

// Any number of labels is accepted when expected_points is kAnyCount (the fuzzer uses this).
constexpr size_t kAnyCount = size_t(-1);
std::vector<uint8_t> read_point_labels(const std::string& path, size_t expected_points);
std::vector<uint8_t> parse_point_labels(std::span<const uint8_t> file, LabelFormat format,
                                        const std::string& name, size_t expected_points);

}  // namespace vkt::io
