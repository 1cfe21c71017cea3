// SPDX-License-Identifier: Apache-2.0
// Point clouds in and out, chosen by file extension:
//   .bin  KITTI Velodyne: float32 x, y, z, reflectance per point, little-endian, no header;
//         the file size must be a multiple of 16 bytes.
//   .pcd  PCD v0.7 (and v0.6/v0.5 headers): DATA ascii, binary or binary_compressed (LZF,
//         fields stored one after another as PCL writes them). Fields x, y, z are required,
//         intensity is optional (also accepted under the names "i" or "reflectance"; 0 when
//         absent); any field order and any other fields; SIZE/TYPE/COUNT as declared (F 4/8,
//         I and U 1/2/4/8). Of a field with COUNT > 1 the first element is taken. Written as
//         binary with fields x y z intensity (float32).
//   .npy  float32 array of shape (N, 3) or (N, 4) (column 3 = intensity; 0 when absent).
// Coordinates are metres in the sensor frame: x forward, y left, z up (KITTI's convention).
//
// Faults throw std::runtime_error "<path>: <what is wrong>": unknown extension, truncated file,
// header disagreeing with the data, unsupported type, zero points, and NaN/Inf values. With
// drop_invalid, points with a non-finite x, y, z or intensity are skipped instead and counted.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vkt::io {

struct Point {
  float x, y, z, intensity;
};
static_assert(sizeof(Point) == 16, "Point is uploaded to the GPU as a vec4");
using PointCloud = std::vector<Point>;

enum class CloudFormat { KittiBin, Pcd, Npy };
// From the extension (.bin, .pcd, .npy; case-insensitive); throws naming the path otherwise.
CloudFormat cloud_format_for(const std::string& path);

PointCloud read_point_cloud(const std::string& path, bool drop_invalid = false);
// As above; `dropped` (optional) receives the number of non-finite points skipped.
PointCloud read_point_cloud(const std::string& path, bool drop_invalid, size_t* dropped);
// The parser proper, on bytes in memory (`name` names the source in errors; fuzzers use this).
PointCloud parse_point_cloud(std::span<const uint8_t> file, CloudFormat format,
                             const std::string& name, bool drop_invalid = false,
                             size_t* dropped = nullptr);

enum class PcdEncoding { Ascii, Binary, BinaryCompressed };

void write_point_cloud(const std::string& path, const PointCloud& cloud);  // .pcd: binary
void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding);

}  // namespace vkt::io
