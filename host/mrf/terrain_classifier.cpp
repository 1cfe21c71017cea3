// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/terrain_classifier.h"

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "host/common/worker_pool.h"
#include "host/grid/cell_feature_table.h"
#include "host/grid/point_filter.h"
#include "host/mrf/gibbs_math.h"

namespace vkt::mrf {
namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

EnergyModel energy_model_from(const grid::ClassModel& model, bool min_count_rule,
                              bool one_sided_obstacle) {
  EnergyModel m;
  m.feature_index = model.feature_index;
  m.mean = model.mean;
  m.stddev = model.stddev;
  for (const auto& name : model.features)
    m.min_count.push_back(min_count_rule ? feature_min_count(name) : 1u);
  m.one_sided[kObstacleLabel].assign(model.features.size(), one_sided_obstacle ? 1 : 0);
  m.offset = model.class_offset;
  // Mixture components: each class's first one in mean/stddev, the rest as extras.
  std::array<bool, 3> first{true, true, true};
  for (const auto& k : model.components) {
    const float we = float(-std::log(double(k.weight)) + double(k.offset));
    const float lo = k.count_from, hi = k.count_to;
    if (first[size_t(k.cls)]) {
      m.mean[size_t(k.cls)] = k.mean;
      m.stddev[size_t(k.cls)] = k.stddev;
      m.weight_energy[size_t(k.cls)] = we;
      m.count_from[size_t(k.cls)] = lo;
      m.count_to[size_t(k.cls)] = hi;
      first[size_t(k.cls)] = false;
    } else {
      m.extra.push_back({k.cls, we, lo, hi, k.mean, k.stddev, {}, {}});
    }
  }
  m.obstacle_lock = model.obstacle_lock;
  m.prepare(grid::kCellFeatureCount, "class model");
  return m;
}

void use_model_sweeps(ClassifierOptions& o, const grid::ClassModel& m) {
  if (!m.sweeps.set) return;
  o.mrf.schedule.t0 = m.sweeps.t0;
  o.mrf.schedule.rate = m.sweeps.rate;
  o.mrf.schedule.tmin = m.sweeps.tmin;
  o.mrf.schedule.stop_fraction = m.sweeps.stop_fraction;
}

struct TerrainClassifier::Gpu {
  Gpu(Context& ctx, const ClassifierOptions& o, const EnergyModel& model,
      const EnergyModel* own_model, int n)
      : features(ctx, o.grid, o.max_points),
        energy(ctx, n, n, grid::kCellFeatureCount, model),
        gibbs(ctx, n, n, o.mrf, o.gibbs_kernel),
        ef(ctx, size_t(n) * n * 4),
        labels(ctx, size_t(n) * n),
        ml(ctx, o.keep_ml_labels ? size_t(n) * n : 1),
        bin_list(ctx, own_model && o.own_cell_features ? 32 : 16),  // the own features' regions
        mrf_list(ctx, 16),
        point_list(ctx, 8) {
    if (o.point_labels) points.emplace(ctx, o.grid, o.point_label, o.max_points);
    if (o.posterior_sweeps > 0)
      posterior.emplace(ctx, n, n, o.mrf, o.posterior_sweeps, o.posterior_temperature);
    if (own_model) {
      own_energy.emplace(ctx, n, n, grid::kCellFeatureCount, *own_model);
      choice.emplace(ctx, size_t(n) * n);
      if (o.own_cell_features) own_features.emplace(ctx, o.grid, o.max_points);
    }
    // Recorded once: energies and initial labels, the whole annealing schedule.
    mrf_list.begin();
    mrf_list.barrier();  // after the binning list submitted just before
    mrf_list.begin_region("feature_energy");
    if (own_energy) {  // two models: each writes its own cells
      energy.record(mrf_list, features.features(), ef, labels, *choice, 0);
      own_energy->record(mrf_list, own_features ? own_features->features() : features.features(),
                         ef, labels, *choice, 1);
    } else {
      energy.record(mrf_list, features.features(), ef, labels);
    }
    mrf_list.end_region();
    if (o.keep_ml_labels) mrf_list.copy(labels, ml);
    mrf_list.begin_region("gibbs_sweeps");
    gibbs.record(mrf_list, ef, labels);
    mrf_list.end_region();
    if (posterior) {
      mrf_list.begin_region("gibbs_posterior");
      posterior->record(mrf_list, ef, labels);
      mrf_list.end_region();
    }
    mrf_list.end();
  }
  grid::CellFeaturePass features;
  FeatureEnergyPass energy;
  GibbsPass gibbs;
  Buffer<float> ef;
  Buffer<uint32_t> labels, ml;
  CommandList bin_list, mrf_list, point_list;
  std::optional<PointLabelPass> points;               // with options.point_labels
  std::optional<GibbsPosteriorPass> posterior;        // with options.posterior_sweeps
  std::optional<FeatureEnergyPass> own_energy;        // with options.own_cell_model
  std::optional<Buffer<uint32_t>> choice;             // its cells (1), uploaded per scan
  std::optional<grid::CellFeaturePass> own_features;  // with options.own_cell_features
  Profiler profiler{false};  // the pass table only, zeroed per scan (no allocation once warm)
};

TerrainClassifier::TerrainClassifier(Context* ctx, const grid::ClassModel& model,
                                     const ClassifierOptions& options)
    : ctx_(ctx),
      options_(options),
      model_(energy_model_from(model, options.min_count_rule, options.one_sided_obstacle)),
      max_z_(model.max_z),
      ground_frame_(model.ground_frame) {
  options_.grid.height_cap_m = model.height_cap_m;  // the cut the model's features were made with
  if (std::isfinite(model.ground_window_m)) options_.grid.ground_window_m = model.ground_window_m;
  options_.grid.validate();
  options_.mrf.schedule.check();
  options_.sensor.validate();
  for (const auto& name : model.features) {
    const grid::CellFeatureInfo* f = grid::find_cell_feature(name);
    uses_remission_ = uses_remission_ || (f && f->needs_remission);
    uses_count_ratio_ =
        uses_count_ratio_ || name == grid::kCellFeatureTable[grid::kCountRatio].name;
  }
  if (options_.max_points == 0) throw std::invalid_argument("classifier: max_points must be > 0");
  if (options_.posterior_sweeps < 0 || options_.posterior_sweeps > 10000)
    throw std::invalid_argument("classifier: posterior sweeps must be in [0, 10000], got " +
                                std::to_string(options_.posterior_sweeps));
  if (!(options_.posterior_temperature >= 0.0f && options_.posterior_temperature <= 1e6f))
    throw std::invalid_argument("classifier: the posterior temperature must be in [0, 1e6], got " +
                                std::to_string(options_.posterior_temperature));
  if (options_.point_labels) {
    options_.point_label.validate();
    // Sized once: classify() only resizes within the capacity (no allocation once warm).
    points_out_.labels.reserve(options_.max_points);
    points_out_.ground_height.reserve(size_t(options_.grid.cells_per_side()) *
                                      size_t(options_.grid.cells_per_side()));
  }
  n_ = options_.grid.cells_per_side();
  size_t cells = size_t(n_) * size_t(n_);
  labels_.assign(cells, kUnknownLabel);
  ml_.assign(options_.keep_ml_labels ? cells : 0, kUnknownLabel);
  wide_.assign(cells, 0);
  if (options_.posterior_sweeps > 0) {
    posterior_counts_.assign(cells * 3, 0);
    posterior_.assign(cells * 3, NAN);
  }
  if (std::isfinite(max_z_)) filtered_.reserve(options_.max_points);
  if (ground_frame_) levelled_.reserve(options_.max_points);
  result_.rows = result_.cols = n_;
  result_.labels = labels_;
  result_.ml_labels = ml_;
  result_.sweeps.changes.reserve(size_t(options_.mrf.schedule.max_sweeps));
  if (options_.cpu_threads < 0 || options_.cpu_threads > WorkerPool::kMaxThreads)
    throw std::invalid_argument("classifier: cpu threads must be in [0, " +
                                std::to_string(WorkerPool::kMaxThreads) + "], got " +
                                std::to_string(options_.cpu_threads));
  if (!ctx_ && options_.cpu_threads != 1)
    cpu_pool_ = std::make_unique<WorkerPool>(options_.cpu_threads);
  if (options_.own_cell_model) prepare_own_model(model);
  if (ctx_) {
    gpu_ = std::make_unique<Gpu>(*ctx_, options_, model_, own_model_ ? &*own_model_ : nullptr, n_);
    warm_up();
  }
}

namespace {
bool same_float(float a, float b) { return a == b || (std::isnan(a) && std::isnan(b)); }
}  // namespace

// The second model bins and filters exactly as the first (its features are the same cells'),
// so what differs between them is the class model alone.
void TerrainClassifier::prepare_own_model(const grid::ClassModel& model) {
  const grid::ClassModel& own = *options_.own_cell_model;
  if (!same_float(own.height_cap_m, model.height_cap_m) ||
      !same_float(own.ground_window_m, model.ground_window_m) ||
      !same_float(own.max_z, model.max_z) || own.ground_frame != model.ground_frame)
    throw std::invalid_argument(
        "classifier: the own-cell model's grid (height cap, ground window, max_z, frame) differs "
        "from the model's");
  if (options_.own_cell_min < 1 || options_.own_cell_min > 65535)
    throw std::invalid_argument("classifier: own-cell returns must be in [1, 65535], got " +
                                std::to_string(options_.own_cell_min));
  if (!ctx_ && options_.cpu_algorithm == CpuAlgorithm::Basic)  // Basic scores in its sweeps
    throw std::invalid_argument("classifier: two class models need the field's sweeps, not basic");
  own_model_ = energy_model_from(own, options_.min_count_rule, options_.one_sided_obstacle);
  const size_t cells = size_t(n_) * size_t(n_);
  own_choice_.assign(cells, 0);
  own_choice_wide_.assign(cells, 0);
  own_count_.assign(cells, 0);
}

size_t TerrainClassifier::choose_cell_models(std::span<const io::Point> model_points,
                                             size_t own_points) {
  std::fill(own_count_.begin(), own_count_.end(), uint16_t(0));
  const grid::CellIndexer bin(options_.grid);
  const size_t n = std::min(own_points, model_points.size());
  size_t kept = 0;
  for (size_t i = 0; i < n; ++i) {
    const io::Point& p = model_points[i];
    if (p.z > max_z_) continue;  // keep_points_below's rule (NaN z kept)
    ++kept;
    const int64_t cell = bin.index(p.x, p.y);
    if (cell >= 0 && own_count_[size_t(cell)] < UINT16_MAX) ++own_count_[size_t(cell)];
  }
  const auto min = uint16_t(options_.own_cell_min);
  for (size_t c = 0; c < own_count_.size(); ++c) own_choice_[c] = own_count_[c] >= min ? 1 : 0;
  return kept;
}

// One whole scan through every pass before the first real one: lavapipe (llvmpipe) compiles a
// shader's machine code on its first dispatch, which made the first classify() several times
// slower than the rest (measured: cell features 320 ms instead of ~10-25 ms under load).
// A synthetic scan of max_points points (so that every buffer is touched once, as a full scan
// touches it): a floor 2 m below the sensor with one raised block, points spread over every
// 4th cell and repeated with small offsets until the buffers are full, so that every kernel
// runs with real work.
void TerrainClassifier::warm_up() {
  std::vector<io::Point> points;
  points.reserve(options_.max_points);
  const float half = options_.grid.half_extent(), step = 4.0f * options_.grid.cell_m;
  for (int k = 0; points.size() < options_.max_points; ++k) {
    const float d = 0.01f * float(k % 16);
    for (float x = -half + 0.25f * step; x < half && points.size() < options_.max_points; x += step)
      for (float y = -half + 0.25f * step; y < half && points.size() < options_.max_points;
           y += step) {
        float z = (std::abs(x) < 3 * step && std::abs(y) < 3 * step) ? -1.0f : -2.0f;
        points.push_back({x + d, y + d, z + 0.5f * d, 0.5f});
      }
  }
  classify(points);
  result_.timings = {};
}

std::string TerrainClassifier::sweep_kernel() const {
  return gpu_ ? to_string(gpu_->gibbs.kernel()) : "cpu";
}

TerrainClassifier::~TerrainClassifier() = default;

// The sensor and ground plane of the scan (always: they are reported), then, for a model of the
// ground frame, the scan levelled to that plane; the count scale when the model uses it
// (remade only when the sensor or its height changed).
std::span<const io::Point> TerrainClassifier::to_model_frame(std::span<const io::Point> points,
                                                             std::span<const uint16_t> rings) {
  const bool have_rings = !rings.empty();
  const sensors::SensorDetection* known =
      options_.sensor.sensor == "auto" ? redetect_.reuse(points.size(), have_rings) : nullptr;
  sensors::find_scan_frame(points, rings, options_.sensor, known, result_.frame);
  if (result_.frame.detected && !result_.frame.detection_reused)
    redetect_.remember(result_.frame.detection, points.size(), have_rings);
  result_.timings.sensor_ms = result_.frame.sensor_ms;
  result_.timings.plane_ms = result_.frame.plane_ms;
  const auto t = std::chrono::steady_clock::now();
  result_.levelled = ground_frame_;
  if (ground_frame_) {
    sensors::level_to_ground(points, result_.frame, levelled_);
    points = levelled_;
  }
  if (!uses_count_ratio_) {
    count_scale_.clear();
  } else if (result_.frame.sensor != scale_sensor_ || result_.frame.height_m != scale_height_ ||
             count_scale_.empty()) {
    sensors::count_scale_table(result_.frame, options_.grid, count_scale_);
    scale_sensor_ = result_.frame.sensor;
    scale_height_ = result_.frame.height_m;
  }
  result_.timings.level_ms = ms_since(t);
  return points;
}

const ScanResult& TerrainClassifier::classify(std::span<const io::Point> points,
                                              std::span<const uint16_t> rings, size_t own_points) {
  if (points.size() > options_.max_points) {
    throw std::invalid_argument("classifier: " + std::to_string(points.size()) +
                                " points exceed max_points " + std::to_string(options_.max_points));
  }
  if (!rings.empty() && rings.size() != points.size())
    throw std::invalid_argument("classifier: " + std::to_string(rings.size()) + " ring ids for " +
                                std::to_string(points.size()) + " points");
  auto t0 = std::chrono::steady_clock::now();
  result_.timings = {};
  result_.remission = grid::has_remission(points);  // stops at the first nonzero remission
  const std::span<const io::Point> input = points;
  points = to_model_frame(points, rings);
  const size_t own_kept = own_model_ ? choose_cell_models(points, own_points) : points.size();
  if (std::isfinite(max_z_)) {
    grid::keep_points_below(points, max_z_, filtered_);
    points = filtered_;
  }
  if (ctx_) {
    classify_vulkan(points, input, points.first(std::min(own_kept, points.size())));
  } else {
    classify_cpu(points, points.first(std::min(own_kept, points.size())));
  }
  finish_counts();
  finish_posterior();
  if (options_.point_labels) label_points(input);
  result_.timings.total_ms = ms_since(t0);
  return result_;
}

void TerrainClassifier::warm_threads(std::chrono::microseconds d) {
  if (cpu_pool_ && !ctx_) cpu_pool_->warm_for(d);
}

void TerrainClassifier::classify_vulkan(std::span<const io::Point> points,
                                        std::span<const io::Point> input,
                                        std::span<const io::Point> own) {
  Gpu& g = *gpu_;
  auto t = std::chrono::steady_clock::now();
  g.features.upload(points, count_scale_);
  if (g.choice) {
    std::copy(own_choice_.begin(), own_choice_.end(), own_choice_wide_.begin());
    g.choice->upload(std::span<const uint32_t>(own_choice_wide_));
  }
  g.bin_list.begin();
  g.bin_list.begin_region("features");
  g.features.record(g.bin_list);
  if (g.own_features) {  // the own points' features for the second model's cells
    g.own_features->upload(own, count_scale_);
    g.own_features->record(g.bin_list);
  }
  g.bin_list.end_region();
  g.bin_list.end();
  result_.timings.upload_ms = ms_since(t);
  if (options_.point_labels) record_point_labels(points, input);
  g.profiler.zero();
  g.bin_list.submit(&g.profiler);
  g.mrf_list.submit(&g.profiler);
  if (options_.point_labels) g.point_list.submit(&g.profiler);
  g.bin_list.wait();
  g.mrf_list.wait();
  if (options_.point_labels) g.point_list.wait();
  for (const PassStats& p : g.profiler.passes()) {
    if (p.name == "features") result_.timings.features_ms = p.total_ms;
    if (p.name == "feature_energy") result_.timings.energy_ms = p.total_ms;
    if (p.name == "gibbs_sweeps") result_.timings.sweeps_ms = p.total_ms;
    if (p.name == "gibbs_posterior") result_.timings.posterior_ms = p.total_ms;
    if (p.name == "point_labels") result_.timings.point_labels_ms = p.total_ms;
  }
  t = std::chrono::steady_clock::now();
  g.labels.download(std::span<uint32_t>(wide_));
  for (size_t i = 0; i < wide_.size(); ++i) labels_[i] = uint8_t(wide_[i] & 3u);
  if (options_.keep_ml_labels) {
    g.ml.download(std::span<uint32_t>(wide_));
    for (size_t i = 0; i < wide_.size(); ++i) ml_[i] = uint8_t(wide_[i] & 3u);
  }
  if (g.posterior) g.posterior->counts().download(std::span<uint32_t>(posterior_counts_));
  result_.sweeps = g.gibbs.stats();
  result_.timings.download_ms = ms_since(t);
}

void TerrainClassifier::classify_cpu(std::span<const io::Point> points,
                                     std::span<const io::Point> own) {
  auto t = std::chrono::steady_clock::now();
  grid::CellFeatures& f = cpu_features_;
  grid::compute_cell_features_cpu(points, options_.grid, count_scale_, cpu_scratch_, f,
                                  cpu_pool_.get());
  FeatureGrid own_fg;
  if (own_model_ && options_.own_cell_features) {
    grid::CellFeatures& o = own_features_;
    grid::compute_cell_features_cpu(own, options_.grid, count_scale_, own_scratch_, o,
                                    cpu_pool_.get());
    own_fg = FeatureGrid{o.rows, o.cols, o.features, o.values};
  }
  result_.timings.features_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  FeatureGrid fg{f.rows, f.cols, f.features, f.values};
  EnergyField& field = cpu_field_;
  const CellModelChoice choice{own_choice_, own_model_ ? &*own_model_ : nullptr,
                               options_.own_cell_features ? &own_fg : nullptr};
  feature_energy_cpu(fg, model_, field, cpu_pool_.get(), own_model_ ? &choice : nullptr);
  result_.timings.energy_ms = ms_since(t);
  t = std::chrono::steady_clock::now();
  std::copy(field.initial.begin(), field.initial.end(), labels_.begin());
  if (options_.keep_ml_labels) ml_ = field.initial;
  result_.sweeps =
      cpu_pool_ && options_.cpu_algorithm == CpuAlgorithm::Feature
          ? gibbs_cpu(field, labels_, options_.mrf, *cpu_pool_)
          : gibbs_cpu(field, labels_, options_.mrf, options_.cpu_algorithm, 0, &fg, &model_);
  result_.timings.sweeps_ms = ms_since(t);
  if (options_.posterior_sweeps > 0) {
    t = std::chrono::steady_clock::now();
    posterior_counts_ = posterior_counts_cpu(
        field, labels_, options_.mrf, options_.posterior_sweeps, options_.posterior_temperature);
    result_.timings.posterior_ms = ms_since(t);
  }
}

// The point-label pass, submitted right after the sweeps' list and waited for with it (one
// submit-and-wait a scan, not two). When the cell features bin the input points unchanged (no
// levelling to a ground frame, no max_z filter) the pass reads the points the features pass
// uploaded; else it uploads the input (every point, those above max_z included).
void TerrainClassifier::record_point_labels(std::span<const io::Point> points,
                                            std::span<const io::Point> input) {
  auto t = std::chrono::steady_clock::now();
  Gpu& g = *gpu_;
  if (points.data() == input.data() && points.size() == input.size())
    g.points->use_points(g.features.points(), input.size());
  else
    g.points->upload(input);
  g.point_list.begin();
  g.point_list.barrier();  // after the sweeps' list (submitted before it), which wrote the labels
  g.points->record(g.point_list, g.labels);  // its own region, "point_labels"
  g.point_list.end();
  point_record_ms_ = ms_since(t);
}

// After the cell labels: every input point (those above max_z included) from the labels of
// its cell and the ground level of the cells around it. On the GPU the pass ran with the
// sweeps (classify_vulkan): its time is the pass's own plus its recording and download.
void TerrainClassifier::label_points(std::span<const io::Point> input) {
  auto t = std::chrono::steady_clock::now();
  if (ctx_) {
    gpu_->points->download(points_out_);
  } else {
    // One thread, not the pool: split over the pool's two parts the step was slower in 7 of 8
    // runs on 2 loaded cores (perf/results/point-labels.md "Session 12").
    point_labels_cpu(input, labels_, options_.grid, options_.point_label, points_out_);
  }
  result_.point_labels = points_out_.labels;
  result_.ground_height = points_out_.ground_height;
  result_.timings.point_labels_ms =
      (ctx_ ? result_.timings.point_labels_ms + point_record_ms_ : 0.0) + ms_since(t);
}

void TerrainClassifier::finish_posterior() {
  if (options_.posterior_sweeps <= 0) return;
  posterior_from_counts(posterior_counts_, labels_, options_.posterior_sweeps, posterior_);
  result_.posterior = posterior_;
}

void TerrainClassifier::finish_counts() {
  result_.cells = {};
  for (uint8_t l : labels_) ++result_.cells[l & 3u];
}

}  // namespace vkt::mrf
