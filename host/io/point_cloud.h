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

// A lidar scan as the sensor gave it, returns only (read_scan; issue 28 item 4). No-returns are
// dropped and counted, never kept as points at the origin: rows at exactly (0, 0, 0) (how
// Ouster's and Velodyne's drivers mark a shot with no echo) and rows with a NaN or infinite x, y
// or z (PCL's organised clouds). Besides x, y, z, intensity a PCD may give per point `ring` (the
// beam; integer 0..65535), `t` (or `time`: the shot's time, in the file's unit) and
// `reflectivity` (Ouster's calibrated reflectivity, kept apart from intensity). An organised
// layout, a PCD with HEIGHT > 1 or an .npy of shape (rows, columns, 3 or 4) (Ouster: 64 x 2048),
// has its beams as rows: the row is the ring where the file has no ring field.
struct Scan {
  PointCloud points;
  std::vector<uint16_t> ring;       // one per point, or empty
  std::vector<double> t;            // one per point, or empty
  std::vector<float> reflectivity;  // one per point, or empty
  size_t file_points = 0;           // rows in the file
  size_t no_returns = 0;            // of them (0, 0, 0) or non-finite x, y, z: dropped
  size_t invalid = 0;               // finite x, y, z but a non-finite other field (drop_invalid)
  size_t rows = 0, cols = 0;        // organised layout; 0 for a list of points
};

// Faults as read_point_cloud's, plus: no returns at all, a ring that is no beam number, more
// than 1024 rows in an organised layout (its rows are beams: stored transposed?), an .npy of
// another shape. A finite point with a NaN intensity, t or reflectivity is a fault unless
// drop_invalid (then dropped, counted in `invalid`).
Scan read_scan(const std::string& path, bool drop_invalid = false);
Scan parse_scan(std::span<const uint8_t> file, CloudFormat format, const std::string& name,
                bool drop_invalid = false);
// .pcd keeps ring, t and reflectivity (fields ring U2, t F8, reflectivity F4 after x y z
// intensity, where the scan has them); .bin and .npy hold x, y, z, intensity only.
enum class PcdEncoding { Ascii, Binary, BinaryCompressed };
void write_scan(const std::string& path, const Scan& scan,
                PcdEncoding encoding = PcdEncoding::Binary);

void write_point_cloud(const std::string& path, const PointCloud& cloud);  // .pcd: binary
void write_pcd(const std::string& path, const PointCloud& cloud, PcdEncoding encoding);

}  // namespace vkt::io
