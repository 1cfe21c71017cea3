// SPDX-License-Identifier: Apache-2.0
#include "host/io/npy.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <stdexcept>

namespace vkt::io {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

size_t itemsize_of(const std::string& dtype) {
  if (dtype == "u1") return 1;
  if (dtype == "i4" || dtype == "f4") return 4;
  if (dtype == "f8") return 8;
  return 0;
}

// A tiny reader for the Python dict literal of an .npy header:
//   {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& name) : s_(text), name_(name) {}

  void parse(std::string& descr, bool& fortran, std::vector<size_t>& shape) {
    bool have_descr = false, have_order = false, have_shape = false;
    expect('{');
    while (true) {
      skip_space();
      if (peek() == '}') break;
      std::string key = string_literal();
      expect(':');
      if (key == "descr") {
        descr = string_literal();
        have_descr = true;
      } else if (key == "fortran_order") {
        fortran = boolean();
        have_order = true;
      } else if (key == "shape") {
        shape = tuple();
        have_shape = true;
      } else {
        bad("unknown header key '" + key + "'");
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      skip_space();
      if (peek() != '}') bad("expected ',' or '}'");
    }
    if (!have_descr || !have_order || !have_shape)
      bad("header lacks descr, fortran_order or shape");
  }

 private:
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }
  void expect(char c) {
    skip_space();
    if (peek() != c) bad(std::string("expected '") + c + "'");
    ++pos_;
  }
  [[noreturn]] void bad(const std::string& what) const {
    fail(name_, "malformed .npy header (" + what + " at offset " + std::to_string(pos_) + ")");
  }
  std::string string_literal() {
    skip_space();
    char q = peek();
    if (q != '\'' && q != '"') bad("expected a string");
    size_t end = s_.find(q, pos_ + 1);
    if (end == std::string::npos) bad("unterminated string");
    std::string out = s_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return out;
  }
  bool boolean() {
    skip_space();
    if (s_.compare(pos_, 4, "True") == 0) return pos_ += 4, true;
    if (s_.compare(pos_, 5, "False") == 0) return pos_ += 5, false;
    bad("expected True or False");
  }
  std::vector<size_t> tuple() {
    std::vector<size_t> dims;
    expect('(');
    while (true) {
      skip_space();
      if (peek() == ')') break;
      if (peek() < '0' || peek() > '9') bad("expected a dimension");
      size_t v = 0;
      while (peek() >= '0' && peek() <= '9') {
        size_t digit = size_t(peek() - '0');
        if (v > (std::numeric_limits<size_t>::max() - digit) / 10) bad("dimension too large");
        v = v * 10 + digit;
        ++pos_;
      }
      dims.push_back(v);
      skip_space();
      if (peek() == ',')
        ++pos_;
      else if (peek() != ')')
        bad("expected ',' or ')'");
    }
    ++pos_;
    return dims;
  }

  const std::string& s_;
  const std::string& name_;
  size_t pos_ = 0;
};

}  // namespace

size_t NpyArray::count() const {
  size_t n = 1;
  for (size_t d : shape) n *= d;
  return n;
}

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file");
  in.seekg(0, std::ios::end);
  std::streamoff size = in.tellg();
  if (size < 0) fail(path, "cannot read file (not a regular file?)");
  in.seekg(0);
  std::vector<uint8_t> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) fail(path, "read error");
  return bytes;
}

// POSIX rather than a stream: a full disk shows in write(2) or close(2) with its errno, where an
// ofstream's buffered last block would fail unseen in its destructor.
void write_file_bytes(const std::string& path, std::span<const uint8_t> bytes) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(path + ": cannot create file: " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += size_t(n);
  }
  const int write_errno = done < bytes.size() ? (errno ? errno : EIO) : 0;
  const bool closed = ::close(fd) == 0;
  if (write_errno == 0 && closed) return;
  const int e = write_errno ? write_errno : errno;
  ::unlink(path.c_str());  // no half-written file stays
  throw WriteError(path + ": cannot write: " + std::strerror(e));
}

NpyArray parse_npy(std::span<const uint8_t> f, const std::string& name) {
  static const uint8_t magic[6] = {0x93, 'N', 'U', 'M', 'P', 'Y'};
  if (f.size() < 10 || std::memcmp(f.data(), magic, 6) != 0)
    fail(name, "not an .npy file (bad magic)");
  int major = f[6];
  size_t header_len = 0, header_start = 0;
  if (major == 1) {
    header_len = size_t(f[8]) | size_t(f[9]) << 8;
    header_start = 10;
  } else if (major == 2 || major == 3) {
    if (f.size() < 12) fail(name, "truncated .npy header");
    header_len = size_t(f[8]) | size_t(f[9]) << 8 | size_t(f[10]) << 16 | size_t(f[11]) << 24;
    header_start = 12;
  } else {
    fail(name, "unsupported .npy version " + std::to_string(major));
  }
  if (header_len > f.size() - header_start) fail(name, "truncated .npy header");
  std::string header(reinterpret_cast<const char*>(f.data() + header_start), header_len);
  while (!header.empty() &&
         (header.back() == '\n' || header.back() == ' ' || header.back() == '\0'))
    header.pop_back();

  std::string descr;
  bool fortran = false;
  NpyArray a;
  HeaderParser(header, name).parse(descr, fortran, a.shape);
  if (fortran) fail(name, "Fortran-order arrays are not supported (save with C order)");
  if (descr.size() != 3) fail(name, "unsupported dtype '" + descr + "'");
  char order = descr[0];
  a.dtype = descr.substr(1);
  size_t item = itemsize_of(a.dtype);
  if (item == 0) fail(name, "unsupported dtype '" + descr + "' (supported: u1, i4, f4, f8)");
  if (order == '>' && item > 1) fail(name, "big-endian arrays are not supported");
  if (order != '<' && order != '|' && order != '>') fail(name, "unsupported dtype '" + descr + "'");
  if (order == '|' && item > 1) fail(name, "unsupported dtype '" + descr + "'");

  size_t count = 1;
  for (size_t d : a.shape) {
    if (d != 0 && count > std::numeric_limits<size_t>::max() / d / item)
      fail(name, "shape too large");
    count *= d;
  }
  size_t data_start = header_start + header_len;
  size_t have = f.size() - data_start;
  size_t want = count * item;
  if (have < want) {
    fail(name, "truncated data: the header's shape needs " + std::to_string(want) +
                   " bytes, the file has " + std::to_string(have));
  }
  if (have > want) {
    fail(name, "the header's shape needs " + std::to_string(want) +
                   " data bytes but the file has " + std::to_string(have));
  }
  a.bytes.assign(f.begin() + std::ptrdiff_t(data_start), f.end());
  return a;
}

NpyArray read_npy(const std::string& path) { return parse_npy(read_file_bytes(path), path); }

template <>
const char* npy_dtype<uint8_t>() {
  return "u1";
}
template <>
const char* npy_dtype<int32_t>() {
  return "i4";
}
template <>
const char* npy_dtype<float>() {
  return "f4";
}
template <>
const char* npy_dtype<double>() {
  return "f8";
}

template <class T>
std::vector<T> read_npy_as(const std::string& path, std::vector<size_t>* shape) {
  NpyArray a = read_npy(path);
  if (a.dtype != npy_dtype<T>()) {
    fail(path, "dtype is " + a.dtype + ", expected " + npy_dtype<T>());
  }
  std::vector<T> out(a.count());
  if (!out.empty()) std::memcpy(out.data(), a.bytes.data(), out.size() * sizeof(T));
  if (shape) *shape = a.shape;
  return out;
}

template <class T>
void write_npy(const std::string& path, std::span<const T> data, const std::vector<size_t>& shape) {
  size_t count = 1;
  for (size_t d : shape) count *= d;
  if (count != data.size()) {
    fail(path, "write_npy: shape holds " + std::to_string(count) + " elements but " +
                   std::to_string(data.size()) + " were given");
  }
  std::string dims;
  for (size_t d : shape) dims += std::to_string(d) + ", ";
  if (shape.size() > 1)
    dims.resize(dims.size() - 2);  // (3, 4) but (5,) for one dimension
  else if (shape.size() == 1)
    dims.pop_back();
  std::string header = std::string("{'descr': '") + (sizeof(T) == 1 ? "|" : "<") + npy_dtype<T>() +
                       "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Pad with spaces and a newline so that the data starts on a multiple of 64 bytes.
  bool v2 = header.size() + 11 > 65535;
  size_t prefix = v2 ? 12 : 10;
  size_t total = (prefix + header.size() + 1 + 63) / 64 * 64;
  header.append(total - prefix - header.size() - 1, ' ');
  header.push_back('\n');
  std::vector<uint8_t> out = {0x93, 'N', 'U', 'M', 'P', 'Y', uint8_t(v2 ? 2 : 1), 0};
  size_t hl = header.size();
  out.push_back(uint8_t(hl));
  out.push_back(uint8_t(hl >> 8));
  if (v2) {
    out.push_back(uint8_t(hl >> 16));
    out.push_back(uint8_t(hl >> 24));
  }
  out.insert(out.end(), header.begin(), header.end());
  const uint8_t* p = reinterpret_cast<const uint8_t*>(data.data());
  out.insert(out.end(), p, p + data.size_bytes());
  write_file_bytes(path, out);
}

#define VKT_NPY_INSTANTIATE(T)                                                      \
  template std::vector<T> read_npy_as<T>(const std::string&, std::vector<size_t>*); \
  template void write_npy<T>(const std::string&, std::span<const T>, const std::vector<size_t>&);
VKT_NPY_INSTANTIATE(uint8_t)
VKT_NPY_INSTANTIATE(int32_t)
VKT_NPY_INSTANTIATE(float)
VKT_NPY_INSTANTIATE(double)

}  // namespace vkt::io
