// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/classify_scans.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "host/common/progress.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/mrf/atomic_outputs.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"

namespace vkt::cli {
namespace fs = std::filesystem;

namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

struct Latency {
  double median = 0, mean = 0, p99 = 0, max = 0;
};

Latency summarise(std::vector<double> v) {
  Latency l;
  if (v.empty()) return l;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  l.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  for (double x : v) l.mean += x / double(n);
  l.p99 = v[std::min(n - 1, size_t(std::ceil(0.99 * double(n))) - 1)];  // nearest rank
  l.max = v.back();
  return l;
}

nlohmann::json latency_json(const Latency& l) {
  return {{"median", l.median}, {"mean", l.mean}, {"p99", l.p99}, {"max", l.max}};
}

// The process's resident memory in kB (VmRSS of /proc/self/status; 0 where there is none): a
// long run's growth shows in --json's resident_kb, one sample every kResidentEvery scans.
constexpr size_t kResidentEvery = 100;
size_t resident_kb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10);
  return 0;
}

// "<file>: <fault>" (the readers already name the file; the classifier does not).
std::string named(const std::string& path, const std::string& what) {
  return what.rfind(path, 0) == 0 ? what : path + ": " + what;
}

}  // namespace

std::vector<ScanJob> expand_scans(const std::vector<std::string>& args) {
  try {
    return io::expand_scans(args);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("SCAN", e.what());
  }
}

void classify_scans(Session& session, const grid::ClassModel& model, mrf::ClassifierOptions options,
                    const std::vector<ScanJob>& jobs, const std::string& out,
                    const SensorFlags& sensor, bool layers) {
  const auto start = std::chrono::steady_clock::now();
  options.max_points = mrf::kFirstMaxPoints;
  options.sensor = sensor.setup();
  mrf::AutoPathClassifier classifier(session.context(), model, options, jobs.size(),
                                     session.auto_measured());
  double setup_ms = ms_since(start);
  std::vector<double> scan_ms, classify_ms;
  std::vector<std::string> failed;
  std::vector<size_t> resident;  // kB after every kResidentEvery-th scan
  size_t points = 0, dropped = 0;
  nlohmann::json sensors = nlohmann::json::object();       // sensor name (or "unknown") -> scans
  nlohmann::json ground_planes = nlohmann::json::array();  // one a scan classified
  {
    Progress progress("classify", jobs.size(), "scans");
    for (const auto& job : jobs) {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        io::Scan read = io::read_scan(job.path);  // no-returns dropped and counted
        const io::PointCloud& cloud = read.points;
        if (cloud.size() > options.max_points) {  // once: buffers for the next power of two
          options.max_points = std::bit_ceil(cloud.size());
          const auto s = std::chrono::steady_clock::now();
          classifier.rebuild(options);
          setup_ms += ms_since(s);
        }
        const mrf::ScanResult& r = classifier.classify(cloud, read.ring);
        session.settle_auto(classifier.choice());
        const mrf::CellLayers cl =
            layers ? mrf::cell_layers(cloud, r.ground_height, options.grid) : mrf::CellLayers{};
        mrf::write_label_outputs_atomic((fs::path(out) / job.stem).string(), r.labels, r.rows,
                                        r.cols, options.grid.cell_m, r.point_labels,
                                        layers ? &cl : nullptr);
        classify_ms.push_back(r.timings.total_ms);
        scan_ms.push_back(ms_since(t0));
        points += cloud.size();
        dropped += read.no_returns;
        nlohmann::json found = sensor_report(sensor, r.frame);
        std::string name = found["name"].is_null() ? "unknown" : found["name"].get<std::string>();
        sensors[name] = sensors.value(name, 0) + 1;
        nlohmann::json plane = ground_plane_report(sensor, r.frame);
        plane["scan"] = job.stem;
        ground_planes.push_back(plane);
      } catch (const VulkanError&) {
        throw;  // the device is gone: every later scan would fail the same way
      } catch (const io::WriteError&) {
        throw;  // a full or vanished output disk: the same
      } catch (const std::exception& e) {
        std::fprintf(stderr, "vkterrain: error: %s\n", named(job.path, e.what()).c_str());
        failed.push_back(job.path);
      }
      progress.advance();
      if ((&job - jobs.data() + 1) % kResidentEvery == 0) resident.push_back(resident_kb());
    }
  }
  const double total_ms = ms_since(start);
  const double work_s = (total_ms - setup_ms) / 1000.0;
  const double rate = work_s > 0 ? double(scan_ms.size()) / work_s : 0.0;
  Latency whole = summarise(scan_ms), inner = summarise(classify_ms);
  if (!session.json()) {
    std::printf(
        "classified %zu of %zu scans in %.2f s on %s (%s): set-up %.0f ms, then %.1f scans/s; "
        "per scan (read, classify, write) median %.1f ms, mean %.1f ms, max %.1f ms; classify "
        "alone median %.1f ms; wrote %s/<scan>/\n",
        scan_ms.size(), jobs.size(), total_ms / 1000.0, session.device().c_str(),
        session.backend().c_str(), setup_ms, rate, whole.median, whole.mean, whole.max,
        inner.median, out.c_str());
  }
  session.finish({{"scans", jobs.size()},
                  {"classified", scan_ms.size()},
                  {"failed", failed},
                  {"points", points},
                  {"dropped", dropped},
                  {"sensors", sensors},
                  {"ground_planes", ground_planes},
                  {"setup_ms", setup_ms},
                  {"scans_per_s", rate},
                  {"per_scan_ms", latency_json(whole)},
                  {"classify_ms", latency_json(inner)},
                  {"resident_kb", resident},
                  {"resident_every", kResidentEvery},
                  {"out", out}});
  if (!failed.empty()) {
    std::string list;
    for (size_t k = 0; k < failed.size() && k < 5; ++k) list += (k ? ", " : "") + failed[k];
    if (failed.size() > 5) list += ", ...";
    throw std::runtime_error(std::to_string(failed.size()) + " of " + std::to_string(jobs.size()) +
                             " scans failed (" + list + ")");
  }
}

}  // namespace vkt::cli
