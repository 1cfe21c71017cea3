// SPDX-License-Identifier: Apache-2.0
// The onboard library API of pipeline A: points in, terrain labels out, once per scan.
//
//   vkt::Context ctx;                                   // or nullptr: the CPU reference path
//   vkt::mrf::TerrainClassifier classifier(&ctx, vkt::grid::ClassModel::builtin(), {});
//   for (;;) {
//     const auto& r = classifier.classify(points);      // std::span<const vkt::io::Point>
//     use(r.labels, r.rows, r.cols);                    // valid until the next classify()
//   }
//
// The constructor creates every pipeline and buffer (sized for options.max_points points),
// records the feature-energy + Gibbs command list once and runs one synthetic scan through it
// (lavapipe compiles each shader on its first dispatch: without this the first real scan took
// several times longer than the others). classify() uploads the points, records
// the small binning list (the point count is a push constant), submits both lists and waits,
// and downloads the labels into storage owned by the classifier: after the first call no
// buffer, pipeline or descriptor set is created (the label and timing storage is reused).
// The CPU path (ctx == nullptr) runs the same algorithms and allocates per call.
// Thread safety: one classifier is used from one thread at a time (it owns a Vulkan context's
// queue submissions); two classifiers on two contexts may run in parallel.
#pragma once
#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/grid/grid_spec.h"
#include "host/io/point_cloud.h"
#include "host/mrf/energy.h"
#include "host/mrf/gibbs.h"
#include "host/mrf/point_labels.h"
#include "host/sensors/scan_frame.h"
#include "runtime/vkt.h"

namespace vkt::mrf {

// The class model's Gaussians as the energy pass uses them (checked, with derived terms);
// min_count_rule: each term's min_count from feature_min_count() (energy.h), else 1.
// one_sided_obstacle: the obstacle class's terms penalise only values below its mean.
EnergyModel energy_model_from(const grid::ClassModel& model, bool min_count_rule = true,
                              bool one_sided_obstacle = false);

struct ClassifierOptions {
  grid::GridSpec grid;          // 100 m at 0.5 m: 200 x 200 cells
  MrfOptions mrf;               // alpha, neighbourhood, update, schedule, seed
  size_t max_points = 262144;   // the largest scan the buffers hold
  bool keep_ml_labels = false;  // also return the per-cell maximum-likelihood labels
  CpuAlgorithm cpu_algorithm = CpuAlgorithm::Feature;  // the CPU path's sweeps
  // The CPU path's threads: the cell features, energies and sweeps split by rows over a pool the
  // classifier keeps (host/common/worker_pool.h); the same labels for any count. 1: none (the
  // caller's thread alone); 0: one a hardware thread (the default of the library, the CLI's
  // `--cpu-threads`, Python and the ROS node; the Dask runner gives each worker 1).
  int cpu_threads = 0;
  // The Vulkan path's sweeps (gibbs.h): Fast = gibbs_chromatic; Tiled = gibbs_tiled (k sweeps
  // per dispatch, same labels); Auto = Tiled on GPU paths, Fast on CPU devices.
  GibbsKernel gibbs_kernel = GibbsKernel::Fast;
  bool min_count_rule = true;       // sparse cells: leave out features they cannot have (energy.h)
  bool one_sided_obstacle = false;  // obstacle terms one-sided (energy.h, EnergyModel::one_sided)
  // Also label every input point (point_labels.h) and make the ground layer. A classify option:
  // when host/mrf/classify_options lands, it moves there with the others.
  bool point_labels = false;
  PointLabelOptions point_label;
  // > 0: after the sweeps, that many more at the final temperature on a copy of the labels,
  // counting per cell how often each label was drawn (gibbs.h, the posterior counts): the
  // posterior layer. 0: nothing of it is created or run.
  int posterior_sweeps = 0;
  float posterior_temperature = 0.0f;  // the chain's temperature; 0: the schedule's last
  // The sensor and its mounting (host/sensors scan_frame.h): found from each scan unless given.
  // A model trained in the ground frame (ClassModel::ground_frame) gets each scan levelled to
  // the ground plane and its count_ratio scaled for the sensor; every model gets them reported.
  sensors::SensorSetup sensor;
  // The temporal classifier's second class model (host/temporal/README.md "Two class models"):
  // a cell with at least own_cell_min of the scan's own returns (the first `own_points` points
  // of classify's input) takes its feature energies from own_cell_model, every other cell from
  // the constructor's model. With own_cell_features those cells' features come from the own
  // points alone (a second feature pass). Null: one model, as before.
  std::shared_ptr<const grid::ClassModel> own_cell_model;
  int own_cell_min = 4;
  bool own_cell_features = false;
};

// classify()'s own_points when every input point is the scan's own.
constexpr size_t kAllOwnPoints = SIZE_MAX;

// The model's annealing schedule (ClassModel::sweeps), when it has one, into options.mrf.
void use_model_sweeps(ClassifierOptions& options, const grid::ClassModel& model);

struct ScanTimings {  // milliseconds; GPU passes from timestamps, the rest wall-clock
  double upload_ms = 0, features_ms = 0, energy_ms = 0, sweeps_ms = 0, download_ms = 0,
         point_labels_ms = 0, posterior_ms = 0, total_ms = 0;
  // The sensor and ground estimation (ScanFrame's sensor_ms + plane_ms), and the levelling and
  // count scale table after it: all inside total_ms.
  double sensor_ms = 0, plane_ms = 0, level_ms = 0;
};

struct ScanResult {
  int rows = 0, cols = 0;
  std::span<const uint8_t> labels;     // rows x cols: 0 road, 1 rough, 2 obstacle, 3 unknown
  std::span<const uint8_t> ml_labels;  // per-cell ML (only with keep_ml_labels)
  std::array<size_t, 4> cells{};       // cells per class
  bool remission = false;  // the scan had remission (grid::has_remission): its terms were used
  // With point_labels: one per input point (kPointRoad ...), and the ground level per cell
  // (rows x cols, m, NaN without a ground reference).
  std::span<const uint8_t> point_labels;
  std::span<const float> ground_height;
  // With posterior_sweeps: rows x cols x 3, the fraction of those sweeps each cell was road,
  // rough, obstacle (NaN in unknown cells).
  std::span<const float> posterior;
  SweepStats sweeps;
  ScanTimings timings;
  sensors::ScanFrame frame;  // the sensor and ground plane found (or given) for this scan
  bool levelled = false;     // the features were computed on the scan levelled to that plane
};

class TerrainClassifier {
 public:
  TerrainClassifier(Context* ctx, const grid::ClassModel& model, const ClassifierOptions& options);
  ~TerrainClassifier();
  TerrainClassifier(const TerrainClassifier&) = delete;
  TerrainClassifier& operator=(const TerrainClassifier&) = delete;

  // Throws std::invalid_argument for more than max_points points (no partial result). Points
  // above the model's max_z (ClassModel::max_z) are left out first. rings: empty, or one ring
  // id per point (a PCD ring field, an organised cloud's rows) for telling the sensor.
  // own_points: the input's leading points that are the scan's own (ClassifierOptions::
  // own_cell_model; the rest fused from earlier scans).
  const ScanResult& classify(std::span<const io::Point> points,
                             std::span<const uint16_t> rings = {},
                             size_t own_points = kAllOwnPoints);
  const ClassifierOptions& options() const { return options_; }
  bool vulkan() const { return ctx_ != nullptr; }
  // Whether the model has remission terms (left out on scans without remission).
  bool uses_remission() const { return uses_remission_; }
  // The CPU path's threads kept awake until its next job, at most d (WorkerPool::warm_for): for
  // a caller that knows a scan is near after an idle spell (the ROS node, while it reads a
  // cloud); 0: they may sleep again. Nothing on the Vulkan path or with one thread; the labels
  // are unaffected.
  void warm_threads(std::chrono::microseconds d);
  // The Vulkan sweeps' shader in use (Auto and fallbacks resolved), "cpu" on the CPU path.
  std::string sweep_kernel() const;

 private:
  // points: the scan as binned (model frame, below max_z); input: as given (the point labels');
  // own: the current scan's own points among them (the second model's features, if any).
  void classify_vulkan(std::span<const io::Point> points, std::span<const io::Point> input,
                       std::span<const io::Point> own);
  void record_point_labels(std::span<const io::Point> points, std::span<const io::Point> input);
  void classify_cpu(std::span<const io::Point> points, std::span<const io::Point> own);
  // The scan in the model's frame (levelled when ground_frame_) and the count scale.
  std::span<const io::Point> to_model_frame(std::span<const io::Point> points,
                                            std::span<const uint16_t> rings);
  void label_points(std::span<const io::Point> input);
  void prepare_own_model(const grid::ClassModel& model);  // checks, own_model_ and its scratch
  // own_choice_ from the own points (model frame, before the max_z filter); returns how many of
  // them the filter keeps (they lead the filtered points).
  size_t choose_cell_models(std::span<const io::Point> model_points, size_t own_points);
  void finish_counts();
  void finish_posterior();  // posterior_ from posterior_counts_
  void warm_up();           // the constructor runs one synthetic scan through the Vulkan passes

  Context* ctx_;
  ClassifierOptions options_;
  EnergyModel model_;
  int n_;
  float max_z_;                    // the model's point filter (ClassModel::max_z)
  bool ground_frame_ = false;      // ClassModel::ground_frame
  bool uses_count_ratio_ = false;  // the model has count_ratio terms
  bool uses_remission_ = false;
  std::vector<io::Point> levelled_;  // the scan levelled to its ground plane (storage reused)
  std::vector<float> count_scale_;   // per cell (empty: count_ratio NaN)
  const sensors::SensorSpec* scale_sensor_ = nullptr;  // what count_scale_ was made for
  double scale_height_ = -1;
  double point_record_ms_ = 0;        // the point-label pass's upload and recording (GPU)
  sensors::SensorRedetect redetect_;  // --sensor auto: the stream's detection, reused
  std::vector<io::Point> filtered_;   // the points below it (storage reused)
  // The CPU path's per-scan buffers, reused: a warm classifier allocates none of them again.
  grid::CellFeatureScratch cpu_scratch_;
  grid::CellFeatures cpu_features_;
  EnergyField cpu_field_;
  std::optional<EnergyModel> own_model_;  // options_.own_cell_model
  std::vector<uint8_t> own_choice_;       // per cell: 1 = own_model_
  std::vector<uint32_t> own_choice_wide_;
  std::vector<uint16_t> own_count_;
  grid::CellFeatures own_features_;  // own_cell_features
  grid::CellFeatureScratch own_scratch_;
  std::unique_ptr<WorkerPool> cpu_pool_;  // cpu_threads != 1 on the CPU path
  ScanResult result_;
  std::vector<uint8_t> labels_, ml_;
  std::vector<uint32_t> wide_;
  std::vector<uint32_t> posterior_counts_;
  std::vector<float> posterior_;
  PointLabelOutput points_out_;
  struct Gpu;
  std::unique_ptr<Gpu> gpu_;
};

}  // namespace vkt::mrf
