// SPDX-License-Identifier: Apache-2.0
// vkterrain features window: accelerometer windows of any length -> one feature row each
// (host/fusion/accel_window.h).
//   features window --input A.csv B.csv ... --rate 50 --out F.npy [--labels-out y.npy] [--bins]
//                   [--no-patterns]
//   features window --list
#include <cstdio>
#include <filesystem>
#include <map>

#include "host/fusion/accel_window.h"
#include "host/io/npy.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using namespace vkt::fusion;

struct WindowArgs {
  std::vector<std::string> inputs;
  std::string out, labels_out, bins = "0:25:1";
  double rate = 50;
  bool list = false, no_patterns = false;
  CommonOptions common;
};

// Label of each input: the index of its folder's name among the sorted folder names.
std::vector<int32_t> folder_labels(const std::vector<std::string>& inputs,
                                   std::vector<std::string>& classes) {
  std::map<std::string, int32_t> index;
  std::vector<std::string> folder;
  for (const auto& p : inputs) {
    folder.push_back(std::filesystem::path(p).parent_path().filename().string());
    index[folder.back()] = 0;
  }
  for (auto& [name, id] : index) {
    id = int32_t(classes.size());
    classes.push_back(name);
  }
  std::vector<int32_t> y;
  for (const auto& f : folder) y.push_back(index[f]);
  return y;
}

void run_window(const WindowArgs& a) {
  Session session(a.common, false);
  WindowFeatureOptions o;
  o.rate_hz = a.rate;
  o.patterns = !a.no_patterns;
  try {
    o.grid = spectral::BinGrid::parse(a.bins);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("--bins: ") + e.what());
  }
  const std::vector<std::string> names = window_feature_names(o);
  if (a.list) {
    if (!a.common.json)
      for (size_t i = 0; i < names.size(); ++i) std::printf("%zu %s\n", i, names[i].c_str());
    session.finish({{"features", names}});
    return;
  }
  if (a.inputs.empty() || a.out.empty())
    throw CLI::ValidationError("features window", "--input and --out are required (or --list)");
  std::vector<float> rows;
  size_t shortest = SIZE_MAX, longest = 0;
  {
    Profiler::CpuScope scope(session.profiler(), "window features (cpu)");
    for (const auto& path : a.inputs) {
      std::vector<double> w = read_window(path);
      try {
        auto f = window_features(w, o);
        rows.insert(rows.end(), f.begin(), f.end());
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(path + ": " + e.what());
      }
      shortest = std::min(shortest, w.size());
      longest = std::max(longest, w.size());
    }
  }
  io::write_npy<float>(a.out, rows, {a.inputs.size(), names.size()});
  nlohmann::json result = {{"output", a.out},
                           {"windows", a.inputs.size()},
                           {"features", names.size()},
                           {"shortest", shortest},
                           {"longest", longest}};
  if (!a.labels_out.empty()) {
    std::vector<std::string> classes;
    std::vector<int32_t> y = folder_labels(a.inputs, classes);
    io::write_npy<int32_t>(a.labels_out, y, {y.size()});
    result["labels"] = a.labels_out;
    result["classes"] = classes;
  }
  if (!a.common.json)
    std::printf("%zu windows (%zu-%zu samples) x %zu features -> %s\n", a.inputs.size(), shortest,
                longest, names.size(), a.out.c_str());
  session.finish(result);
}

}  // namespace

void register_window_commands(CommandGroups& groups) {
  static WindowArgs a;
  CLI::App* c = groups.features->add_subcommand(
      "window",
      "accelerometer windows of any length -> PSD on a fixed frequency grid (dB) and time "
      "statistics of the detrended signal and a bag of symbolic patterns at three scales; the "
      "length is not a feature");
  c->add_option("--input", a.inputs,
                "windows: .csv/.txt (one value a line, optional header) or "
                "1-D .npy, m/s^2");
  c->add_option("--rate", a.rate, "sampling rate in Hz")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--bins", a.bins, "PSD bands start:stop:step in Hz")->capture_default_str();
  c->add_option("--out", a.out, "output .npy, float32, windows x features");
  c->add_option("--labels-out", a.labels_out,
                "int32 label per window: its folder's index among the sorted folder names");
  c->add_flag("--no-patterns", a.no_patterns,
              "leave out the bag of symbolic patterns (PSD and time statistics only)");
  c->add_flag("--list", a.list, "name the features and exit");
  add_common_options(c, a.common, false);
  c->callback([] { run_window(a); });
}

}  // namespace vkt::cli
