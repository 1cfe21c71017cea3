// vkterrain.TerrainClassifier: pipeline A's onboard classifier (host/mrf/terrain_classifier.h)
// built once, then classify() per scan. The options are the CLI's `classify` flags by the same
// names and defaults, and the model names are the CLI's (host/grid/model_names.h), so that the
// same scan and seed give the CLI's labels byte for byte.
#include <pybind11/stl.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstring>

#include "host/grid/model_names.h"
#include "host/mrf/terrain_classifier.h"
#include "python/src/bindings.h"

namespace vkt::py {
namespace {

// The scan size the buffers are first made for: one HDL-64E scan (about 120k points) fits.
constexpr size_t kDefaultMaxPoints = size_t(1) << 17;

struct ScanResult {
  pb::array_t<uint8_t> labels;
  pb::dict cells, timings;
  int sweeps = 0;
  size_t points = 0;
};

class Classifier {
 public:
  Classifier(const std::optional<std::string>& model, float grid_size, float cell,
             const std::string& backend, std::optional<int> device, float alpha, int sweeps,
             std::optional<float> t0, std::optional<float> rate, std::optional<float> tmin,
             std::optional<double> stop_fraction, int neighbourhood, const std::string& schedule,
             uint32_t seed, std::optional<size_t> max_points)
      : model_name_(model.value_or(grid::default_model_name())) {
    if (!grid::is_builtin_model_name(model_name_)) require_file(model_name_);
    try {
      model_ = grid::class_model_named(model_name_);
    } catch (const std::runtime_error& e) {
      bad_argument("model", e.what());
    }
    o_.grid.size_m = grid_size;
    o_.grid.cell_m = cell;
    check_grid("grid_size", "cell");
    if (!std::isfinite(alpha) || alpha < 0) bad_argument("alpha", "must be a finite number >= 0");
    o_.mrf.alpha = alpha;
    if (neighbourhood != 4 && neighbourhood != 8) bad_argument("neighbourhood", "must be 8 or 4");
    o_.mrf.neighbourhood =
        neighbourhood == 4 ? mrf::Neighbourhood::Four : mrf::Neighbourhood::Eight;
    if (schedule != "chromatic" && schedule != "synchronous")
      bad_argument("schedule", "'" + schedule + "' is not one of: chromatic, synchronous");
    o_.mrf.update = schedule == "synchronous" ? mrf::Update::Synchronous : mrf::Update::Chromatic;
    // As `vkterrain classify`: the CLI's defaults, and the model's own schedule (a real-scan
    // model's short one) unless the caller sets any of t0, rate, tmin, stop_fraction.
    o_.mrf.schedule.t0 = t0.value_or(3.0f);
    o_.mrf.schedule.rate = rate.value_or(0.96f);
    o_.mrf.schedule.tmin = tmin.value_or(0.05f);
    o_.mrf.schedule.max_sweeps = sweeps;
    o_.mrf.schedule.stop_fraction = stop_fraction.value_or(0.0);
    if (!t0 && !rate && !tmin && !stop_fraction) mrf::use_model_sweeps(o_, model_);
    try {
      o_.mrf.schedule.check();
    } catch (const std::invalid_argument& e) {
      bad_argument("sweeps/t0/rate/tmin/stop_fraction", e.what());
    }
    o_.mrf.seed = seed;
    if (max_points && *max_points == 0) bad_argument("max_points", "must be > 0");
    o_.max_points = max_points.value_or(kDefaultMaxPoints);
    choice_ = choose(backend, device);  // every Vulkan device runs the grid (MomentPath)
    build();
  }

  ScanResult classify(pb::handle points_obj) {
    PointsArg pts = points_arg(points_obj);
    // The lock is taken with the GIL released (else a second thread waiting for it would hold
    // the GIL that the first needs to return), and the result is copied out before it is let go.
    std::vector<uint8_t> labels;
    int rows = 0, cols = 0, sweeps = 0;
    std::array<size_t, 4> cells{};
    mrf::ScanTimings t;
    {
      pb::gil_scoped_release release;
      std::lock_guard<std::mutex> hold(lock_);
      if (pts.points.size() > o_.max_points) {
        // A bigger scan than the buffers hold: make them once for the next power of two.
        o_.max_points = std::bit_ceil(pts.points.size());
        build_locked();
      }
      const mrf::ScanResult& res = impl_->classify(pts.points);
      labels.assign(res.labels.begin(), res.labels.end());
      rows = res.rows, cols = res.cols, sweeps = res.sweeps.sweeps;
      cells = res.cells;
      t = res.timings;
    }
    ScanResult r;
    r.points = pts.points.size();
    r.labels = pb::array_t<uint8_t>({pb::ssize_t(rows), pb::ssize_t(cols)});
    std::memcpy(r.labels.mutable_data(), labels.data(), labels.size());
    const char* names[4] = {"road", "rough", "obstacle", "unknown"};
    for (int c = 0; c < 4; ++c) r.cells[names[c]] = cells[c];
    r.sweeps = sweeps;
    r.timings["upload"] = t.upload_ms;
    r.timings["cell_features"] = t.features_ms;
    r.timings["feature_energy"] = t.energy_ms;
    r.timings["gibbs_sweeps"] = t.sweeps_ms;
    r.timings["download"] = t.download_ms;
    r.timings["classify"] = t.total_ms;
    return r;
  }

  const std::string& backend() const { return choice_.backend; }
  const std::string& device() const { return choice_.device; }
  const std::string& model() const { return model_name_; }
  size_t max_points() const { return o_.max_points; }
  double setup_ms() const { return setup_ms_; }
  float cell() const { return o_.grid.cell_m; }

 private:
  void check_grid(const char* size_arg, const char* cell_arg) {
    try {
      o_.grid.validate();
    } catch (const std::invalid_argument& e) {
      std::string what = e.what();
      bad_argument(what.rfind("cell", 0) == 0 ? cell_arg : size_arg, what);
    }
  }
  void build() {
    pb::gil_scoped_release release;
    build_locked();
  }
  void build_locked() {
    auto t0 = std::chrono::steady_clock::now();
    impl_.reset();
    impl_ = std::make_unique<mrf::TerrainClassifier>(choice_.context.get(), model_, o_);
    setup_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }

  std::string model_name_;
  grid::ClassModel model_;
  mrf::ClassifierOptions o_;
  BackendChoice choice_;  // declared before impl_: the classifier goes first
  std::unique_ptr<mrf::TerrainClassifier> impl_;
  std::mutex lock_;
  double setup_ms_ = 0;
};

}  // namespace

void register_classifier(pb::module_& m) {
  pb::class_<ScanResult>(m, "ScanResult",
                         "One scan's terrain grid, returned by TerrainClassifier.classify().\n\n"
                         "Every attribute owns its memory (nothing changes on the next call).")
      .def_readonly("labels", &ScanResult::labels,
                    "(rows, cols) uint8 class ids: 0 road, 1 rough, 2 obstacle, 3 unknown. Row 0 "
                    "is ahead\nof the sensor, column 0 on its left (host/grid/README.md).")
      .def_readonly("cells", &ScanResult::cells,
                    "cells per class: {road, rough, obstacle, unknown}")
      .def_readonly("sweeps", &ScanResult::sweeps, "Gibbs sweeps run (fewer with stop_fraction)")
      .def_readonly("timings", &ScanResult::timings,
                    "milliseconds: upload, cell_features, feature_energy, gibbs_sweeps, download\n"
                    "(GPU passes from timestamps) and classify (the whole call in C++)")
      .def_readonly("points", &ScanResult::points, "points classified")
      .def("__repr__", [](const ScanResult& r) -> std::string {
        return "<ScanResult " + std::to_string(r.labels.shape(0)) + " x " +
               std::to_string(r.labels.shape(1)) + " cells, " + std::to_string(r.sweeps) +
               " sweeps, " + pb::repr(r.cells).cast<std::string>() + ">";
      });

  pb::class_<Classifier>(m, "TerrainClassifier", R"doc(
Pipeline A: a lidar scan to a sensor-centred grid of road / rough / obstacle / unknown cells
(cell features, the class model's feature energy, then annealed Gibbs sweeps of a Potts MRF).

Build one and reuse it: the constructor creates the device context, every pipeline and buffer
and runs one synthetic scan (a few hundred ms); classify() then costs only the scan's work.

Arguments (the `vkterrain classify` flags by the same names and defaults):
  model          "sim" (the simulator's built-in model), None (the CLI's default model) or the
                 path of a model JSON written by `vkterrain train`
  grid_size      grid side in metres (100: 200 x 200 cells of 0.5 m)
  cell           cell side in metres
  backend        "auto" (Vulkan if it works, else the CPU with a RuntimeWarning), "vulkan" or
                 "cpu" (the CPU reference: same labels)
  device         Vulkan device index (vkterrain.devices()); None: VKTERRAIN_DEVICE or the best
  alpha          weight of the feature energy (000 Eq. 1)
  sweeps, t0, rate, tmin   the annealing schedule: at most `sweeps` sweeps, temperature t0 *
                 rate^k down to tmin
  stop_fraction  stop once fewer than this fraction of cells change in a sweep (0: off)
                 t0, rate, tmin, stop_fraction: None (all four) takes the model's own schedule
                 where it has one, as `vkterrain classify` does; else 3.0, 0.96, 0.05 and 0
  neighbourhood  8 or 4;  schedule: "chromatic" or "synchronous"
  seed           the Gibbs sampler's seed (the same seed gives the same labels)
  max_points     points the buffers are made for (default 131072); a bigger scan remakes
                 them once, for the next power of two

Raises ValueError naming a bad argument, FileNotFoundError for a missing model file and
RuntimeError carrying the Vulkan error when the device fails. One classifier serves one thread
at a time (calls from several threads take turns); the GIL is released while it works, so
classifiers on several devices run in parallel.

Example:
    clf = vkterrain.TerrainClassifier(model="sim", backend="cpu")
    result = clf.classify(vkterrain.read_points("scan.bin"))
    result.labels          # (200, 200) uint8
)doc")
      .def(pb::init<const std::optional<std::string>&, float, float, const std::string&,
                    std::optional<int>, float, int, std::optional<float>, std::optional<float>,
                    std::optional<float>, std::optional<double>, int, const std::string&, uint32_t,
                    std::optional<size_t>>(),
           pb::arg("model") = pb::none(), pb::arg("grid_size") = 100.0f, pb::arg("cell") = 0.5f,
           pb::arg("backend") = "auto", pb::arg("device") = pb::none(), pb::kw_only(),
           pb::arg("alpha") = 0.8f, pb::arg("sweeps") = 100, pb::arg("t0") = pb::none(),
           pb::arg("rate") = pb::none(), pb::arg("tmin") = pb::none(),
           pb::arg("stop_fraction") = pb::none(), pb::arg("neighbourhood") = 8,
           pb::arg("schedule") = "chromatic", pb::arg("seed") = 1u,
           pb::arg("max_points") = pb::none())
      .def("classify", &Classifier::classify, pb::arg("points"), R"doc(
Classifies one scan.

points: (N, 4) float32 x, y, z, intensity (used in place, no copy, when C-contiguous) or
(N, 3) float32 x, y, z (one copy, intensity 0), metres in the sensor frame. A wrong dtype or
shape, an empty array or a NaN/Inf raises ValueError naming `points`. Returns a ScanResult.
)doc")
      .def_property_readonly("backend", &Classifier::backend, "\"vulkan\" or \"cpu\"")
      .def_property_readonly("device", &Classifier::device, "the device's name, or \"cpu\"")
      .def_property_readonly("model", &Classifier::model, "the model's name or path")
      .def_property_readonly("cell", &Classifier::cell, "cell side in metres")
      .def_property_readonly("max_points", &Classifier::max_points, "points the buffers hold")
      .def_property_readonly("setup_ms", &Classifier::setup_ms,
                             "milliseconds the last set-up of pipelines and buffers took")
      .def("__repr__", [](const Classifier& c) -> std::string {
        return "<TerrainClassifier model=" + c.model() + " backend=" + c.backend() + " device='" +
               c.device() + "'>";
      });
}

}  // namespace vkt::py
