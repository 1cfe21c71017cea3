// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/atomic_outputs.h"

#include "host/io/npy.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <stdexcept>

#include "host/io/npy.h"

namespace vkt::mrf {
namespace fs = std::filesystem;

namespace {

std::string temporary_name() {
  static std::atomic<unsigned> counter{0};
  char host[64] = "host";
  gethostname(host, sizeof host - 1);
  return ".tmp-" + std::string(host) + "-" + std::to_string(getpid()) + "-" +
         std::to_string(counter++);
}

void move_into_place(const std::string& from, const std::string& to) {
  std::error_code ec;
  fs::rename(from, to, ec);  // rename(2): atomic, replaces an existing file
  if (ec) throw std::runtime_error(to + ": cannot rename the temporary file: " + ec.message());
}

// A message about DIR/.tmp-.../labels.npy names DIR/labels.npy: the file the user asked for.
std::string final_names(std::string what, const std::string& tmp, const std::string& dir) {
  for (size_t at = what.find(tmp); at != std::string::npos; at = what.find(tmp, at + dir.size()))
    what.replace(at, tmp.size(), dir);
  return what;
}

}  // namespace

OutputPaths write_label_outputs_atomic(const std::string& dir, std::span<const uint8_t> labels,
                                       int rows, int cols, float cell_m,
                                       std::span<const uint8_t> point_labels,
                                       const CellLayers* layers) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create the directory: " + ec.message());
  const std::string tmp = (fs::path(dir) / temporary_name()).string();
  OutputPaths t;
  try {
    t = write_label_outputs(tmp, labels, rows, cols, cell_m, layers);
    if (!point_labels.empty()) {
      t.point_labels = tmp + "/point_labels.npy";
      io::write_npy(t.point_labels, point_labels, {point_labels.size()});
    }
  } catch (const io::WriteError& e) {
    fs::remove_all(tmp, ec);  // nothing of this scan's outputs stays
    throw io::WriteError(final_names(e.what(), tmp, dir));
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  OutputPaths p{dir + "/labels.npy", dir + "/labels.png", dir + "/map.pgm", dir + "/map.yaml"};
  move_into_place(t.png, p.png);
  move_into_place(t.pgm, p.pgm);
  move_into_place(t.yaml, p.yaml);
  for (const std::string& f : t.layers) {
    p.layers.push_back(dir + "/" + fs::path(f).filename().string());
    move_into_place(f, p.layers.back());
  }
  if (!t.point_labels.empty()) {
    p.point_labels = dir + "/point_labels.npy";
    move_into_place(t.point_labels, p.point_labels);
  }
  move_into_place(t.npy, p.npy);
  fs::remove_all(tmp, ec);
  return p;
}

size_t remove_stale_temporaries(const std::string& dir) {
  size_t removed = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.is_directory() && e.path().filename().string().rfind(".tmp-", 0) == 0) {
      fs::remove_all(e.path(), ec);
      ++removed;
    }
  }
  return removed;
}

}  // namespace vkt::mrf
