// SPDX-License-Identifier: Apache-2.0
#include "host/io/scan_list.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <stdexcept>

namespace vkt::io {
namespace fs = std::filesystem;
namespace {

bool is_scan_file(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".bin" || ext == ".pcd" || ext == ".npy";
}

std::vector<fs::path> scans_in(const fs::path& dir) {
  fs::path from = fs::is_directory(dir / "velodyne") ? dir / "velodyne" : dir;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(from))
    if (e.is_regular_file() && is_scan_file(e.path())) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty())
    throw std::invalid_argument(from.string() + ": no .bin, .pcd or .npy scans in it");
  return files;
}

}  // namespace

std::vector<ScanJob> expand_scans(const std::vector<std::string>& paths) {
  std::vector<ScanJob> jobs;
  std::map<std::string, std::string> seen;  // stem -> path
  for (const auto& a : paths) {
    std::error_code ec;
    if (!fs::exists(a, ec)) throw std::invalid_argument(a + ": no such file or directory");
    std::vector<fs::path> files = fs::is_directory(a) ? scans_in(a) : std::vector<fs::path>{a};
    for (const auto& f : files) {
      std::string stem = f.stem().string();
      auto [it, fresh] = seen.emplace(stem, f.string());
      if (!fresh)
        throw std::invalid_argument(f.string() + " and " + it->second + " would both write " +
                                    stem + "/");
      jobs.push_back({f.string(), stem});
    }
  }
  return jobs;
}

}  // namespace vkt::io
