// SPDX-License-Identifier: Apache-2.0
// NumPy .npy arrays in and out (format versions 1.0 and 2.0; 3.0 is read like 2.0).
// Supported: little-endian (or byte-order-free '|u1'), C order, dtypes u1, i4, f4, f8.
// Every fault (missing file, bad magic, truncated header or data, big-endian or Fortran order,
// unsupported dtype, shape disagreeing with the data size) throws std::runtime_error
// "<path>: <what is wrong>".
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace vkt::io {

struct NpyArray {
  std::string dtype;  // "u1", "i4", "f4" or "f8"
  std::vector<size_t> shape;
  std::vector<uint8_t> bytes;  // count() * itemsize bytes, C order, little-endian
  size_t count() const;        // product of shape (1 for a 0-d array)
};

NpyArray read_npy(const std::string& path);
// Parses an .npy image held in memory (`name` names it in errors; the fuzzer uses this).
NpyArray parse_npy(std::span<const uint8_t> file, const std::string& name);

// The dtype code of T: "u1" (uint8_t), "i4" (int32_t), "f4" (float), "f8" (double).
template <class T>
const char* npy_dtype();
template <>
const char* npy_dtype<uint8_t>();
template <>
const char* npy_dtype<int32_t>();
template <>
const char* npy_dtype<float>();
template <>
const char* npy_dtype<double>();

// Reads `path` and checks that its dtype is exactly T's; `shape` (optional) receives the shape.
template <class T>
std::vector<T> read_npy_as(const std::string& path, std::vector<size_t>* shape);

// Writes a version 1.0 file (2.0 if the header needs it). data.size() must equal prod(shape).
template <class T>
void write_npy(const std::string& path, std::span<const T> data, const std::vector<size_t>& shape);

// An output that could not be written (a full disk, a read-only or vanished directory): the
// message names the file and the system's reason. A batch stops on it, since every later
// write would fail the same way, where a bad input only skips its scan.
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Whole file into memory; throws "<path>: cannot open" / "<path>: read error".
std::vector<uint8_t> read_file_bytes(const std::string& path);
// Throws WriteError "<path>: cannot write: <reason>" and removes what it wrote of the file.
void write_file_bytes(const std::string& path, std::span<const uint8_t> bytes);

}  // namespace vkt::io
