// SPDX-License-Identifier: Apache-2.0
#include "tools/vkterrain/classify_scans.h"

#include <signal.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>

#include "host/common/progress.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/mrf/atomic_outputs.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"
#include "host/temporal/drive_map.h"
#include "host/temporal/drive_poses.h"
#include "ros/bag/bag_io.h"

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

// SIGINT / SIGTERM while the scans run. The handler only records the signal; the loop looks at
// it before each scan and between its read and its classification, so the scan in hand writes
// all its outputs or none, and the run stops within one stage of one scan. SA_RESTART: a read
// the signal lands in carries on rather than failing the scan with EINTR. SA_RESETHAND: a second
// signal takes the default action (the process ends at once, leaving at most a hidden .tmp-
// directory, which --resume clears).
volatile std::sig_atomic_t g_signal = 0;
extern "C" void record_signal(int s) { g_signal = s; }

class StopOnSignal {
  using Action = struct sigaction;

 public:
  StopOnSignal() {
    g_signal = 0;
    Action sa{};
    sa.sa_handler = record_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART | SA_RESETHAND;
    install(SIGINT, sa, &old_int_);
    install(SIGTERM, sa, &old_term_);
  }
  ~StopOnSignal() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;
  int signal() const { return g_signal; }

 private:
  // A signal ignored when the process started (a shell's `cmd &` ignores SIGINT) stays ignored.
  static void install(int s, const Action& sa, Action* old) {
    sigaction(s, nullptr, old);
    if (old->sa_handler != SIG_IGN) sigaction(s, &sa, nullptr);
  }
  Action old_int_{}, old_term_{};
};

const char* signal_name(int s) {
  return s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "a signal";
}

// Whether DIR/<stem>/ already holds every output this run writes: labels.npy is renamed into place
// last (host/mrf/atomic_outputs.h), so with it there the files before it are complete; the others
// are looked for too, in case the earlier run wrote fewer (no --point-labels, no --layers).
bool outputs_complete(const fs::path& dir, bool point_labels, bool layers) {
  std::vector<const char*> names = {"labels.npy", "labels.png", "map.pgm", "map.yaml"};
  if (point_labels) names.push_back("point_labels.npy");
  if (layers)
    names.insert(names.end(),
                 {"ground_height.npy", "max_height.npy", "point_count.npy", "posterior.npy"});
  std::error_code ec;
  for (const char* n : names)
    if (!fs::is_regular_file(dir / n, ec)) return false;
  return true;
}

// What --json's ground_planes says of one scan (ground_plane_report's fields), kept per scan as
// plain numbers and turned into JSON once at the end: a JSON object a scan held through the
// run grew a 10,000-scan soak's resident memory by about 1.2 kB a scan (perf/results/soak.md).
struct PlaneRecord {
  size_t job = 0;  // index into the jobs (its stem)
  sensors::GroundPlane plane;
  bool estimated = false, fallback = false;
  double height_m = 0, plane_ms = 0;
};

PlaneRecord plane_record(size_t job, const sensors::ScanFrame& f) {
  return {job, f.plane, f.estimated, f.fallback, f.height_m, f.plane_ms};
}

nlohmann::json ground_planes_json(const SensorFlags& sensor, const std::vector<ScanJob>& jobs,
                                  const std::vector<PlaneRecord>& records) {
  nlohmann::json all = nlohmann::json::array();
  for (const PlaneRecord& r : records) {
    sensors::ScanFrame f;
    f.plane = r.plane;
    f.estimated = r.estimated;
    f.fallback = r.fallback;
    f.height_m = r.height_m;
    f.plane_ms = r.plane_ms;
    nlohmann::json plane = ground_plane_report(sensor, f);
    plane["scan"] = jobs[r.job].stem;
    all.push_back(std::move(plane));
  }
  return all;
}

// "<file>: <fault>" (the readers already name the file; the classifier does not).
std::string named(const std::string& path, const std::string& what) {
  return what.rfind(path, 0) == 0 ? what : path + ": " + what;
}

// --fused-out: the classifier's input (the scan, then the fused points), as a training scan.
void write_fused(const std::string& out, const std::string& stem,
                 std::span<const io::Point> points) {
  const fs::path dir = fs::path(out) / stem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw io::WriteError(dir.string() + ": cannot create the directory: " + ec.message());
  io::Scan scan;
  scan.points.assign(points.begin(), points.end());
  io::write_scan((dir / "scan.bin").string(), scan);
}

}  // namespace

std::vector<ScanJob> expand_scans(const std::vector<std::string>& args) {
  try {
    return io::expand_scans(args);
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("SCAN", e.what());
  }
}

Interrupted::Interrupted(int signal, const std::string& what)
    : std::runtime_error(what), signal(signal) {}

void classify_scans(Session& session, const grid::ClassModel& model, mrf::ClassifierOptions options,
                    const std::vector<ScanJob>& jobs, const std::string& out,
                    const SensorFlags& sensor, bool layers, const TemporalRun& drive, bool resume) {
  // --temporal: every pose first (a bad pose file fails before any set-up).
  temporal::DrivePoses poses;
  std::optional<temporal::TemporalFusion> fusion;
  std::optional<temporal::DriveMap> drive_map;
  std::optional<temporal::LabelCarry> carry;
  if (drive.on) {
    const bool bag =
        std::any_of(jobs.begin(), jobs.end(), [](const ScanJob& j) { return j.message >= 0; });
    if (bag && !drive.poses.empty())
      throw std::runtime_error("--poses: a bag's poses come from its /tf (--odom-frame)");
    if (bag)  // through tf2, as vkterrain_node gets them (ros/bag/bag_io.h)
      poses.pose = ros::bag_poses(jobs, drive.odom_frame, poses.drive);
    else
      poses = temporal::drive_poses(jobs, drive.poses);
    fusion.emplace(drive.options, options.grid);
    if (drive.carry_labels) carry.emplace(drive.carry, options.grid);
    if (!drive.map_out.empty()) drive_map.emplace(options.grid, 20000, layers);
  }
  size_t fused = 0;
  const auto start = std::chrono::steady_clock::now();
  const StopOnSignal stop;  // from here: set-up, then the scans
  options.max_points = mrf::kFirstMaxPoints;
  options.sensor = sensor.setup();
  mrf::AutoPathClassifier classifier(session.context(), model, options, jobs.size(),
                                     session.auto_measured());
  double setup_ms = ms_since(start);
  // Per scan, reserved for every scan at once: a long run's records grow by their own bytes
  // only (about 100 a scan), never by a vector's doubling.
  std::vector<double> scan_ms, classify_ms;
  std::vector<PlaneRecord> planes;  // one a scan classified (--json's ground_planes)
  scan_ms.reserve(jobs.size());
  classify_ms.reserve(jobs.size());
  planes.reserve(jobs.size());
  std::vector<std::string> failed;
  std::vector<size_t> resident;                          // kB after every kResidentEvery-th scan
  size_t points = 0, dropped = 0, skipped = 0;           // skipped: complete already (--resume)
  nlohmann::json sensors = nlohmann::json::object();     // sensor name (or "unknown") -> scans
  nlohmann::json remissions = nlohmann::json::object();  // remission_key -> scans
  {
    Progress progress("classify", jobs.size(), "scans");
    for (const auto& job : jobs) {
      if (stop.signal()) break;
      const fs::path dir = fs::path(out) / job.stem;
      if (resume) {
        std::error_code ec;
        if (fs::is_directory(dir, ec)) mrf::remove_stale_temporaries(dir.string());
        if (outputs_complete(dir, options.point_labels, layers)) {
          ++skipped;
          progress.advance();
          continue;
        }
      }
      const auto t0 = std::chrono::steady_clock::now();
      try {
        io::Scan read = ros::read_job_scan(job);  // a file or a bag's cloud; no-returns dropped
        const std::string scale =
            remission_key(io::normalise_remission(read.points, read.reflectivity));
        if (stop.signal()) break;  // before the longest stage
        const io::PointCloud& cloud = read.points;
        const size_t k = size_t(&job - jobs.data());
        std::span<const io::Point> input = cloud;
        if (fusion) {  // the scan, then the earlier scans' points (a new drive starts afresh)
          if (k > 0 && poses.drive[k] != poses.drive[k - 1]) {
            fusion->reset();
            if (carry) carry->reset();
          }
          input = fusion->fuse(cloud, poses.pose[k]);
          fused += fusion->stats().fused;
          if (!drive.fused_out.empty()) write_fused(drive.fused_out, job.stem, input);
        }
        if (input.size() > options.max_points) {  // once: buffers for the next power of two
          options.max_points = std::bit_ceil(input.size());
          const auto s = std::chrono::steady_clock::now();
          classifier.rebuild(options);
          setup_ms += ms_since(s);
        }
        // Ring ids are the scan's own (for --sensor auto): none once fused points follow it.
        const std::span<const uint16_t> rings = input.size() == read.ring.size()
                                                    ? std::span<const uint16_t>(read.ring)
                                                    : std::span<const uint16_t>();
        const mrf::ScanResult& r = classifier.classify(input, rings, cloud.size());
        session.settle_auto(classifier.choice());
        const mrf::CellLayers cl =
            layers ? mrf::cell_layers(cloud, r.ground_height, options.grid, r.posterior)
                   : mrf::CellLayers{};
        // The scan's own points lead the input: their labels are the first cloud.size().
        const auto own =
            r.point_labels.empty() ? r.point_labels : r.point_labels.first(cloud.size());
        // --carry-labels: cells without own returns take their world cell's remembered label.
        const std::span<const uint8_t> labels =
            carry ? carry->apply(r.labels, r.rows, r.cols, cloud, poses.pose[k]) : r.labels;
        mrf::write_label_outputs_atomic(dir.string(), labels, r.rows, r.cols, options.grid.cell_m,
                                        own, layers ? &cl : nullptr);
        if (drive_map)
          drive_map->add(labels, r.rows, r.cols, poses.pose[k], layers ? &cl : nullptr);
        classify_ms.push_back(r.timings.total_ms);
        scan_ms.push_back(ms_since(t0));
        points += cloud.size();
        dropped += read.no_returns;
        nlohmann::json found = sensor_report(sensor, r.frame);
        std::string name = found["name"].is_null() ? "unknown" : found["name"].get<std::string>();
        sensors[name] = sensors.value(name, 0) + 1;
        remissions[scale] = remissions.value(scale, 0) + 1;
        planes.push_back(plane_record(k, r.frame));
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
  if (drive_map) drive_map->write(drive.map_out);
  const double total_ms = ms_since(start);
  const double work_s = (total_ms - setup_ms) / 1000.0;
  const double rate = work_s > 0 ? double(scan_ms.size()) / work_s : 0.0;
  Latency whole = summarise(scan_ms), inner = summarise(classify_ms);
  const size_t not_done = jobs.size() - scan_ms.size() - failed.size() - skipped;
  if (!session.json()) {
    if (skipped) std::printf("skipped %zu scans whose outputs were complete (--resume)\n", skipped);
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
                  {"skipped", skipped},
                  {"not_done", not_done},
                  {"interrupted",
                   stop.signal() ? nlohmann::json(signal_name(stop.signal())) : nlohmann::json()},
                  {"failed", failed},
                  {"points", points},
                  {"dropped", dropped},
                  {"sensors", sensors},
                  {"remission_scales", remissions},
                  {"ground_planes", ground_planes_json(sensor, jobs, planes)},
                  {"setup_ms", setup_ms},
                  {"scans_per_s", rate},
                  {"per_scan_ms", latency_json(whole)},
                  {"classify_ms", latency_json(inner)},
                  {"resident_kb", resident},
                  {"resident_every", kResidentEvery},
                  {"out", out},
                  {"temporal", drive.on},
                  {"fused_points", fused}});
  if (stop.signal()) {
    throw Interrupted(stop.signal(),
                      std::string("interrupted by ") + signal_name(stop.signal()) + ": " +
                          std::to_string(scan_ms.size()) + " of " + std::to_string(jobs.size()) +
                          " scans classified, " + std::to_string(skipped) + " complete already, " +
                          std::to_string(not_done) +
                          " not done (their outputs untouched); the same command with --resume "
                          "does the rest");
  }
  if (!failed.empty()) {
    std::string list;
    for (size_t k = 0; k < failed.size() && k < 5; ++k) list += (k ? ", " : "") + failed[k];
    if (failed.size() > 5) list += ", ...";
    throw std::runtime_error(std::to_string(failed.size()) + " of " + std::to_string(jobs.size()) +
                             " scans failed (" + list + ")");
  }
}

}  // namespace vkt::cli
