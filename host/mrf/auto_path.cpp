// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/auto_path.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace vkt::mrf {
namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

std::string format(const char* pattern, double a, double b, double c) {
  char buf[256];
  std::snprintf(buf, sizeof buf, pattern, a, b, c);
  return buf;
}

// Milliseconds of one classify() of `points` on `c`; `result` gets its result (the classifier's
// own storage, the same object on every call).
double time_one(TerrainClassifier& c, std::span<const io::Point> points,
                std::span<const uint16_t> rings, size_t own_points, const ScanResult** result) {
  auto t = std::chrono::steady_clock::now();
  *result = &c.classify(points, rings, own_points);
  return ms_since(t);
}

// VKTERRAIN_AUTO_MEASURE_MS, else kMeasureWorthMs.
double measure_worth_ms() {
  const char* v = std::getenv("VKTERRAIN_AUTO_MEASURE_MS");
  if (!v || !*v) return kMeasureWorthMs;
  char* end = nullptr;
  double ms = std::strtod(v, &end);
  if (*end != '\0' || !(ms >= 0))
    throw std::invalid_argument(std::string("VKTERRAIN_AUTO_MEASURE_MS='") + v +
                                "' is not a number of milliseconds >= 0");
  return ms;
}

}  // namespace

AutoPathClassifier::AutoPathClassifier(Context* ctx, const grid::ClassModel& model,
                                       const ClassifierOptions& options, size_t expected_scans,
                                       bool measure)
    : ctx_(ctx), model_(model), options_(options), expected_scans_(expected_scans) {
  if (!ctx_) {
    choice_ = {"cpu", "no Vulkan context"};
  } else if (!measure) {
    choice_ = {"vulkan", "Vulkan asked for"};
  } else if (ctx_->info().type != "cpu") {
    choice_ = {"vulkan", "a GPU"};
  } else if (expected_scans_ == 1) {
    choice_ = {"cpu", kOneScanReason};
  } else {
    choice_ = {"undecided", "measured on the first scan"};
    measure_worth_ms();  // a bad VKTERRAIN_AUTO_MEASURE_MS fails here, before any scan
  }
  Context* first = choice_.choice == "vulkan" ? ctx_ : nullptr;
  current_ = std::make_unique<TerrainClassifier>(first, model_, options_);
}

AutoPathClassifier::~AutoPathClassifier() = default;

const ScanResult& AutoPathClassifier::classify(std::span<const io::Point> points,
                                               std::span<const uint16_t> rings, size_t own_points) {
  if (choice_.choice == "undecided") return measure_first(points, rings, own_points);
  return current_->classify(points, rings, own_points);
}

// The first scan through both paths, twice each in turn, the faster of each pair kept: one
// sample of each on a loaded machine can be off by several times. The faster path stays. The
// Vulkan classifier's set-up is reported but not counted against it: it is paid once, and the
// rest of the run is what the choice decides. Each classifier keeps its own result, so the
// chosen one's is returned as it is.
const ScanResult& AutoPathClassifier::measure_first(std::span<const io::Point> points,
                                                    std::span<const uint16_t> rings,
                                                    size_t own_points) {
  TerrainClassifier& cpu = *current_;
  const ScanResult *on_cpu = nullptr, *on_vulkan = nullptr;
  double cpu_ms = time_one(cpu, points, rings, own_points, &on_cpu);
  const double batch_ms = double(expected_scans_) * cpu_ms;
  if (expected_scans_ > 0 && batch_ms < measure_worth_ms()) {
    choice_ = {"cpu",
               format("the whole run on the CPU path, %.0f scans x %.1f ms (the first) = %.1f s, "
                      "is too short to repay Vulkan's set-up: not measured",
                      double(expected_scans_), cpu_ms, batch_ms / 1000),
               false, cpu_ms};
    return *on_cpu;
  }
  auto t = std::chrono::steady_clock::now();
  auto vulkan = std::make_unique<TerrainClassifier>(ctx_, model_, options_);
  choice_.vulkan_setup_ms = ms_since(t);
  double vulkan_ms = time_one(*vulkan, points, rings, own_points, &on_vulkan);
  cpu_ms = std::min(cpu_ms, time_one(cpu, points, rings, own_points, &on_cpu));
  vulkan_ms = std::min(vulkan_ms, time_one(*vulkan, points, rings, own_points, &on_vulkan));
  choice_.cpu_ms = cpu_ms;
  choice_.vulkan_ms = vulkan_ms;
  choice_.measured = true;
  const bool vulkan_faster = vulkan_chosen(cpu_ms, vulkan_ms);
  choice_.choice = vulkan_faster ? "vulkan" : "cpu";
  choice_.reason = format(
      "measured on the first scan (best of 2 each): CPU path %.1f ms, Vulkan %.1f ms (its set-up "
      "%.0f ms)",
      cpu_ms, vulkan_ms, choice_.vulkan_setup_ms);
  if (!vulkan_faster && vulkan_ms < cpu_ms)
    choice_.reason += format("; Vulkan only %.0f %% faster, under the %.0f %% margin: the CPU path",
                             100.0 * (1.0 - vulkan_ms / cpu_ms), 100.0 * kVulkanMargin, 0);
  if (!vulkan_faster) return *on_cpu;  // the Vulkan classifier goes; the CPU one keeps its result
  current_ = std::move(vulkan);
  return *on_vulkan;
}

void AutoPathClassifier::rebuild(const ClassifierOptions& options) {
  options_ = options;
  Context* ctx = current_->vulkan() ? ctx_ : nullptr;
  current_.reset();
  current_ = std::make_unique<TerrainClassifier>(ctx, model_, options_);
}

}  // namespace vkt::mrf
