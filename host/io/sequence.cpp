// SPDX-License-Identifier: Apache-2.0
#include "host/io/sequence.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vkt::io {
namespace fs = std::filesystem;
namespace {

constexpr double kRigidTolerance = 1e-4;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw std::runtime_error(name + ": " + what);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Exactly 12 finite numbers in `line`, else the reason.
std::string parse_twelve(std::string_view line, Pose& p) {
  size_t k = 0, i = 0;
  while (true) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i == line.size()) break;
    size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (k == 12) return "more than 12 numbers";
    double x = 0;
    auto r = std::from_chars(line.data() + i, line.data() + j, x);
    if (r.ec != std::errc() || r.ptr != line.data() + j)
      return "not a number: '" + std::string(line.substr(i, std::min<size_t>(j - i, 32))) + "'";
    if (!std::isfinite(x)) return "a number that is not finite";
    p.m[k++] = x;
    i = j;
  }
  if (k != 12) return "expected 12 numbers (a row-major 3 x 4 pose), got " + std::to_string(k);
  return "";
}

}  // namespace

Pose compose(const Pose& a, const Pose& b) {
  Pose c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      double s = j == 3 ? a.t(i) : 0.0;
      for (int k = 0; k < 3; ++k) s += a.r(i, k) * b.m[size_t(4 * k + j)];
      c.m[size_t(4 * i + j)] = s;
    }
  }
  return c;
}

Pose inverse(const Pose& a) {
  Pose c;
  for (int i = 0; i < 3; ++i) {
    double s = 0;
    for (int j = 0; j < 3; ++j) {
      c.m[size_t(4 * i + j)] = a.r(j, i);
      s -= a.r(j, i) * a.t(j);
    }
    c.m[size_t(4 * i + 3)] = s;
  }
  return c;
}

std::string rigid_error(const Pose& p) {
  for (double x : p.m)
    if (!std::isfinite(x)) return "not rigid: a value that is not finite";
  double worst = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double s = 0;
      for (int k = 0; k < 3; ++k) s += p.r(k, i) * p.r(k, j);
      worst = std::max(worst, std::abs(s - (i == j ? 1.0 : 0.0)));
    }
  const double det = p.r(0, 0) * (p.r(1, 1) * p.r(2, 2) - p.r(1, 2) * p.r(2, 1)) -
                     p.r(0, 1) * (p.r(1, 0) * p.r(2, 2) - p.r(1, 2) * p.r(2, 0)) +
                     p.r(0, 2) * (p.r(1, 0) * p.r(2, 1) - p.r(1, 1) * p.r(2, 0));
  char buf[96];
  if (worst > kRigidTolerance) {
    std::snprintf(buf, sizeof buf, "not rigid: R^T R differs from I by %.3g", worst);
    return buf;
  }
  if (std::abs(det - 1.0) > kRigidTolerance) {
    std::snprintf(buf, sizeof buf, "not rigid: det R is %.3g, not 1 (a reflection)", det);
    return buf;
  }
  return "";
}

Point apply(const Pose& p, const Point& q) {
  auto row = [&](int i) {
    return float(p.r(i, 0) * q.x + p.r(i, 1) * q.y + p.r(i, 2) * q.z + p.t(i));
  };
  return {row(0), row(1), row(2), q.intensity};
}

std::vector<Pose> parse_poses(std::string_view text, const std::string& name) {
  std::vector<Pose> poses;
  size_t line_no = 0;
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) {
      if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) break;  // trailing blanks
      fail(name, "line " + std::to_string(line_no) + ": empty line");
    }
    Pose p;
    std::string why = parse_twelve(line, p);
    if (why.empty()) why = rigid_error(p);
    if (!why.empty()) fail(name, "line " + std::to_string(line_no) + ": " + why);
    poses.push_back(p);
  }
  if (poses.empty()) fail(name, "no poses in it");
  return poses;
}

Pose parse_calib_tr(std::string_view text, const std::string& name) {
  size_t line_no = 0;
  while (!text.empty()) {
    size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view{} : text.substr(nl + 1);
    ++line_no;
    if (line.substr(0, 3) != "Tr:") continue;
    Pose p;
    std::string why = parse_twelve(line.substr(3), p);
    if (why.empty()) why = rigid_error(p);
    if (!why.empty()) fail(name, "line " + std::to_string(line_no) + " (Tr:): " + why);
    return p;
  }
  fail(name, "no Tr: line (the velodyne to camera-0 transform)");
}

std::vector<Pose> read_pose_file(const std::string& path) {
  return parse_poses(read_text(path), path);
}

bool has_sequence_poses(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::is_regular_file(fs::path(dir) / "poses.txt", ec);
}

std::vector<Pose> read_sequence_poses(const std::string& dir) {
  const std::string poses_path = (fs::path(dir) / "poses.txt").string();
  const std::string calib_path = (fs::path(dir) / "calib.txt").string();
  std::error_code ec;
  if (!fs::is_regular_file(calib_path, ec))
    fail(calib_path, "missing (a sequence folder's poses need its Tr: line)");
  const Pose tr = parse_calib_tr(read_text(calib_path), calib_path);
  const Pose tr_inv = inverse(tr);
  std::vector<Pose> poses = read_pose_file(poses_path);
  for (Pose& p : poses) p = compose(tr_inv, compose(p, tr));
  return poses;
}

size_t frame_number(const std::string& path) {
  const std::string stem = fs::path(path).stem().string();
  size_t k = 0;
  auto r = std::from_chars(stem.data(), stem.data() + stem.size(), k);
  if (stem.empty() || r.ec != std::errc() || r.ptr != stem.data() + stem.size())
    fail(path, "the file name is no frame number (a sequence folder's scans are NNNNNN.bin)");
  return k;
}

}  // namespace vkt::io
