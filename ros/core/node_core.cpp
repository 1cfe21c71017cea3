// SPDX-License-Identifier: Apache-2.0
#include "ros/core/node_core.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <thread>

#include "ros/core/cloud2.h"
#include "ros/core/node_settings.h"
#include "host/mrf/auto_path.h"

#include "host/grid/model_names.h"
#include "host/mrf/outputs.h"
#include "host/sensors/sensor_detect.h"
#include "host/sensors/sensor_table.h"
#include "host/temporal/temporal_fusion.h"

namespace vkt::ros {
namespace {

bool parse_bool(const std::string& name, const std::string& t) {
  if (t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  throw std::invalid_argument(name + ": must be true or false, got " + t);
}

template <typename T>
T parse_number(const std::string& name, const std::string& t, T low, T high, const char* what) {
  try {
    size_t used = 0;
    const double v = std::stod(t, &used);
    if (used == t.size() && std::isfinite(v) && v >= double(low) && v <= double(high) &&
        (std::is_floating_point_v<T> || v == std::floor(v)))
      return T(v);
  } catch (const std::exception&) {}
  throw std::invalid_argument(name + ": must be " + what + ", got " + t);
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int8_t occupancy_of(uint8_t label) {
  switch (label) {
    case 0: return kOccupancyRoad;
    case 1: return kOccupancyRough;
    case 2: return kOccupancyObstacle;
    default: return kOccupancyUnknown;
  }
}

void occupancy_from_labels(std::span<const uint8_t> labels, int rows, int cols,
                           std::vector<int8_t>& out) {
  if (rows != cols || labels.size() != size_t(rows) * size_t(cols))
    throw std::invalid_argument("occupancy: the label grid must be square and rows x cols");
  const int n = rows;
  out.resize(labels.size());
  // Cell i along x (from -half) is row n-1-i; cell j along y (from -half) is col n-1-j.
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      out[size_t(j) * n + i] = occupancy_of(labels[size_t(n - 1 - i) * n + (n - 1 - j)]);
}

void set_node_setting(NodeSettings& s, const std::string& name, const std::string& text) {
  if (name == "backend") {
    if (text != "auto" && text != "vulkan" && text != "cpu")
      throw std::invalid_argument("backend: must be one of auto, vulkan, cpu, got " + text);
    s.backend = text;
  } else if (name == "device") {
    try {
      size_t used = 0;
      s.device = std::stoi(text, &used);
      if (used != text.size() || s.device < -1) throw std::invalid_argument(text);
    } catch (const std::exception&) {
      throw std::invalid_argument("device: must be a device index (or -1), got " + text);
    }
  } else if (name == "point_labels") {
    s.point_labels = parse_bool(name, text);
  } else if (name == "layers") {
    s.layers = parse_bool(name, text);
  } else if (name == "posterior_sweeps") {  // the ranges of classify --posterior-sweeps
    s.posterior_sweeps = parse_number<int>(name, text, 0, 10000, "an integer 0..10000");
  } else if (name == "posterior_temperature") {
    s.posterior_temperature = parse_number<float>(name, text, 0.0f, 1e6f, "a number 0..1e6");
  } else if (name == "temporal_max_age") {  // the ranges of classify's flags
    s.temporal_options.max_age = parse_number<int>(name, text, 1, 100000, "frames 1..100000");
  } else if (name == "temporal_fill_below") {
    s.temporal_options.fill_below = parse_number<int>(name, text, 1, 65535, "returns 1..65535");
  } else if (name == "temporal_fill_in") {
    if (text == "world")
      s.temporal_options.fill_in = temporal::FillRule::World;
    else if (text == "sensor")
      s.temporal_options.fill_in = temporal::FillRule::Sensor;
    else if (text == "both")
      s.temporal_options.fill_in = temporal::FillRule::Both;
    else
      throw std::invalid_argument(name + ": must be one of world, sensor, both, got " + text);
  } else if (name == "temporal_points") {
    s.temporal_options.points_per_cell = parse_number<int>(name, text, 1, 64, "points 1..64");
  } else if (name == "temporal_carve") {
    s.temporal_options.carve = parse_bool(name, text);
  } else if (name == "warm_threads") {
    s.warm_threads = parse_bool(name, text);
  } else if (name == "temporal") {
    s.temporal = parse_bool(name, text);
  } else if (name == "odom_frame") {
    if (text.empty() || text.find_first_of(" \t") != std::string::npos)
      throw std::invalid_argument("odom_frame: must be a frame name, got '" + text + "'");
    s.odom_frame = text;
  } else if (name == "tf_wait") {
    s.tf_wait_s = parse_number<double>(name, text, 0.0, 10.0, "seconds 0..10");
  } else if (name == "sensor") {
    if (text != "auto" && !sensors::find_sensor(text))
      throw std::invalid_argument("sensor: must be auto or one of " + sensors::sensor_names() +
                                  ", got " + text);
    s.sensor = text;
  } else if (const mrf::ClassifyOption* o = mrf::find_classify_option(name)) {
    mrf::set_option(s.values, *o, text);
  } else {
    throw std::invalid_argument(name + ": no such parameter");
  }
}

std::vector<std::string> parameter_names() {
  std::vector<std::string> names = {"backend",
                                    "device",
                                    "point_labels",
                                    "layers",
                                    "posterior_sweeps",
                                    "posterior_temperature",
                                    "sensor",
                                    "temporal",
                                    "odom_frame",
                                    "tf_wait",
                                    "warm_threads",
                                    "temporal_max_age",
                                    "temporal_fill_below",
                                    "temporal_fill_in",
                                    "temporal_points",
                                    "temporal_carve"};
  for (const auto& o : mrf::classify_options()) names.push_back(o.name);
  return names;
}

struct NodeCore::Impl {
  NodeSettings settings;
  std::unique_ptr<Context> ctx;
  mrf::ClassifierOptions options;
  std::unique_ptr<mrf::AutoPathClassifier> classifier;
  std::optional<temporal::TemporalFusion> fusion;  // the temporal parameter
  io::Scan scan;                                   // storage reused cloud after cloud
  std::vector<int8_t> occupancy;
  std::vector<uint8_t> points;
  mrf::CellLayers layers;
  NodeOutput out;
  std::string sensor;
  uint32_t faults_seen = 0;  // a bit per CloudFault kind
  size_t skipped = 0;

  explicit Impl(const NodeSettings& s);
  const NodeOutput* process(const Cloud2View& cloud, CloudError* error,
                            const RigidTransform* sensor_to_odom);
  std::span<const io::Point> fuse(const RigidTransform* sensor_to_odom);
  void fill_grid(const mrf::ScanResult& r);
  void finish_outputs();
  const mrf::ScanResult* last = nullptr;  // the cloud process() classified, for finish_outputs
};

namespace {

// The node's CPU threads for cpu_threads 0: one a core less one, at least one. In a ROS graph the
// classifier shares its cores with roscpp's receive thread and the driver or player; a pool of one
// thread a core waits, at every Gibbs phase, for the core one of them holds (quiet 2-core VM:
// callback p50 14.4 ms with two threads, 12.2 ms with one; perf/results/ros.md, session 12).
int node_cpu_threads(int given) {
  if (given != 0) return given;
  const unsigned cores = std::thread::hardware_concurrency();  // 0: not known
  return cores > 1 ? int(cores - 1) : 1;
}

NodeSettings settings_of(const Parameters& parameters) {
  NodeSettings s;
  for (const auto& [name, text] : parameters) set_node_setting(s, name, text);
  return s;
}

}  // namespace

NodeCore::NodeCore(const Parameters& p) : impl_(std::make_unique<Impl>(settings_of(p))) {}
NodeCore::NodeCore(const NodeSettings& s) : impl_(std::make_unique<Impl>(s)) {}
NodeCore::~NodeCore() = default;

NodeCore::Impl::Impl(const NodeSettings& s) : settings(s) {
  mrf::check(settings.values);
  const grid::ClassModel model = grid::class_model_named(settings.values.model);
  options = mrf::classifier_options(settings.values, model);
  options.cpu_threads = node_cpu_threads(options.cpu_threads);
  options.max_points = mrf::kFirstMaxPoints;
  options.point_labels = settings.point_labels || settings.layers;  // the ground layer needs them
  options.posterior_sweeps = settings.layers ? settings.posterior_sweeps : 0;
  options.posterior_temperature = settings.posterior_temperature;
  // classify --temporal's store (host/temporal/temporal_fusion.h; its defaults unless given).
  if (settings.temporal) {
    settings.temporal_options.validate(options.grid);
    fusion.emplace(settings.temporal_options, options.grid);
  }
  if (settings.backend != "cpu") {
    ContextOptions co;
    co.device = settings.device;
    ctx = std::make_unique<Context>(co);
  }
  // A stream: on a CPU-type device auto times both paths on the first cloud and keeps the faster.
  classifier = std::make_unique<mrf::AutoPathClassifier>(ctx.get(), model, options, 0,
                                                         settings.backend == "auto");
  sensor = settings.sensor;
  out.cells = options.grid.cells_per_side();
  out.cell_m = options.grid.cell_m;
  out.origin_m[0] = out.origin_m[1] = -options.grid.half_extent();
}

const NodeOutput* NodeCore::process(const Cloud2View& cloud, CloudError* error,
                                    const RigidTransform* sensor_to_odom) {
  const NodeOutput* out = impl_->process(cloud, error, sensor_to_odom);
  if (out) impl_->finish_outputs();
  return out;
}

const NodeOutput* NodeCore::process_grid(const Cloud2View& cloud, CloudError* error,
                                         const RigidTransform* sensor_to_odom) {
  return impl_->process(cloud, error, sensor_to_odom);
}

const NodeOutput& NodeCore::finish_outputs() {
  impl_->finish_outputs();
  return impl_->out;
}

// The classifier's input: the cloud alone, or with temporal and a pose, the cloud followed by the
// earlier clouds' points in its frame (the store then takes this cloud). Without a pose the store
// is left as it was: the cloud cannot be placed in odom.
std::span<const io::Point> NodeCore::Impl::fuse(const RigidTransform* sensor_to_odom) {
  out.fused = false;
  out.fused_points = 0;
  if (!fusion || !sensor_to_odom) return scan.points;
  io::Pose pose;
  pose_of(*sensor_to_odom, pose.m.data());
  if (const std::string why = io::rigid_error(pose); !why.empty())
    throw std::invalid_argument("the cloud's pose in " + settings.odom_frame + ": " + why);
  std::span<const io::Point> input = fusion->fuse(scan.points, pose);
  out.fused = true;
  out.fused_points = fusion->stats().fused;
  return input;
}

// With warm_threads: the CPU path's threads woken as the cloud arrives and kept spinning until
// the classifier's first job, so that it does not wait for them to wake from the idle time
// between clouds. The reader and the sensor frame come first (about 2 ms quiet); at most
// kWarmLimit of spinning, none after the scan. Off by default (perf/results/ros.md: on the
// loaded 2-core VM the spinning thread took the core the reader needed).
namespace {
constexpr std::chrono::milliseconds kWarmLimit{5};

struct ThreadsWarm {
  mrf::AutoPathClassifier* classifier;  // nullptr: the warm_threads parameter is off
  explicit ThreadsWarm(mrf::AutoPathClassifier* c) : classifier(c) {
    if (classifier) classifier->warm_threads(kWarmLimit);
  }
  ~ThreadsWarm() {
    if (classifier) classifier->warm_threads(std::chrono::microseconds(0));
  }
};
}  // namespace

const NodeOutput* NodeCore::Impl::process(const Cloud2View& cloud, CloudError* error,
                                          const RigidTransform* sensor_to_odom) {
  const ThreadsWarm warm(settings.warm_threads ? classifier.get() : nullptr);
  auto t = std::chrono::steady_clock::now();
  CloudError e = cloud2_to_scan(cloud, scan);
  if (e) {
    ++skipped;
    if (error) *error = std::move(e);
    return nullptr;
  }
  out.convert_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  const std::span<const io::Point> input = fuse(sensor_to_odom);
  out.fuse_ms = fusion ? ms_since(t) : 0.0;
  if (input.size() > options.max_points) {  // once: buffers for the next power of two
    options.max_points = std::bit_ceil(input.size());
    classifier->rebuild(options);
  }
  if (sensor == "auto") {  // told once, from the first cloud (its rings where it has them)
    sensors::SensorDetection d = sensors::detect_sensor(scan.points, scan.ring);
    sensor = d.matched && d.closest ? d.closest->name : "unknown";
  }
  // Ring ids are the cloud's own, as classify passes them: none once fused points follow it.
  const std::span<const uint16_t> rings = input.size() == scan.ring.size()
                                              ? std::span<const uint16_t>(scan.ring)
                                              : std::span<const uint16_t>();
  const mrf::ScanResult& r = classifier->classify(input, rings);
  out.classify_ms = r.timings.total_ms;
  const mrf::ScanTimings& k = r.timings;
  out.classify_parts = {k.sensor_ms + k.plane_ms + k.level_ms, k.features_ms, k.energy_ms,
                        k.sweeps_ms, k.point_labels_ms};
  t = std::chrono::steady_clock::now();
  fill_grid(r);
  out.output_ms = ms_since(t);
  last = &r;
  return &out;
}

void NodeCore::Impl::fill_grid(const mrf::ScanResult& r) {
  occupancy_from_labels(r.labels, r.rows, r.cols, occupancy);
  out.occupancy = occupancy.data();
  for (int c = 0; c < 4; ++c) out.cells_per_class[c] = r.cells[size_t(c)];
  out.point_count = 0;
  out.points = nullptr;
  out.ground_height = out.max_height = out.posterior = nullptr;
  out.cell_points = nullptr;
}

// The labelled cloud and layers of the cloud's own points (the fused ones lead to labels in the
// grid only), as classify writes point_labels.npy and the layers.
void NodeCore::Impl::finish_outputs() {
  if (!last) return;
  const mrf::ScanResult& r = *last;
  last = nullptr;
  const auto t = std::chrono::steady_clock::now();
  const auto own = r.point_labels.first(std::min(r.point_labels.size(), scan.points.size()));
  if (settings.point_labels) {
    labelled_cloud(scan.points, own, points);
    out.points = points.data();
    out.point_count = scan.points.size();
  }
  if (settings.layers) {
    mrf::cell_layers_into(scan.points, r.ground_height, options.grid, r.posterior, layers);
    out.ground_height = layers.ground_height.data();
    out.max_height = layers.max_height.data();
    out.cell_points = layers.point_count.data();
    out.posterior = layers.posterior.empty() ? nullptr : layers.posterior.data();
  }
  out.output_ms += ms_since(t);
}

bool NodeCore::first_of_kind(const CloudError& e) {
  const uint32_t bit = 1u << unsigned(e.fault);
  const bool first = !(impl_->faults_seen & bit);
  impl_->faults_seen |= bit;
  return first;
}

std::string NodeCore::backend() const {
  return impl_->classifier->classifier().vulkan() ? "vulkan" : "cpu";
}
std::string NodeCore::device() const { return impl_->ctx ? impl_->ctx->info().name : "cpu"; }
std::string NodeCore::sensor() const { return impl_->sensor; }
int NodeCore::cpu_threads() const { return impl_->options.cpu_threads; }
bool NodeCore::point_labels() const { return impl_->settings.point_labels; }
bool NodeCore::layers() const { return impl_->settings.layers; }
bool NodeCore::temporal() const { return impl_->settings.temporal; }
std::string NodeCore::odom_frame() const { return impl_->settings.odom_frame; }
double NodeCore::tf_wait_s() const { return impl_->settings.tf_wait_s; }
size_t NodeCore::skipped() const { return impl_->skipped; }

}  // namespace vkt::ros
