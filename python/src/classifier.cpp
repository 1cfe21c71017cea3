// SPDX-License-Identifier: Apache-2.0
// vkterrain.TerrainClassifier: pipeline A's onboard classifier (host/mrf/terrain_classifier.h)
// built once, then classify() per scan. Its keywords are the CLI's `classify` options, from the
// same table (host/mrf/classify_options.h: names, defaults, ranges, help), and the model names
// are the CLI's (host/grid/model_names.h), so that the same scan and seed give the CLI's labels
// byte for byte. vkterrain.classify_options() hands the table to Python (the Dask runner's flags).
#include <pybind11/stl.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <sstream>

#include "host/common/long_run.h"
#include "host/grid/model_names.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"
#include "host/mrf/terrain_classifier.h"
#include "host/temporal/label_carry.h"
#include "host/temporal/temporal_fusion.h"
#include "python/src/bindings.h"

namespace vkt::py {
namespace {

// The arguments that may come by position, in this order; the rest are keyword-only.
constexpr const char* kPositional[] = {"model", "grid_size", "cell", "backend", "device"};

// A Python value for a numeric option: an int (or anything with __index__, not a bool) for an
// integer option, a real number for the rest. ValueError naming the option otherwise.
double number_arg(const mrf::ClassifyOption& o, pb::handle v) {
  const bool text = pb::isinstance<pb::str>(v) || pb::isinstance<pb::bytes>(v);
  if (o.is_integer()) {
    if (text || pb::isinstance<pb::bool_>(v) || !PyIndex_Check(v.ptr()))
      bad_argument(o.name, "must be an integer, got " + pb::repr(v).cast<std::string>());
    pb::object i = pb::reinterpret_steal<pb::object>(PyNumber_Index(v.ptr()));
    if (!i) throw pb::error_already_set();
    return PyLong_AsDouble(i.ptr());  // beyond 2^53 inexact, and refused by the range anyway
  }
  if (text || pb::isinstance<pb::bool_>(v) || !PyNumber_Check(v.ptr()))
    bad_argument(o.name, "must be a number, got " + pb::repr(v).cast<std::string>());
  const double x = PyFloat_AsDouble(v.ptr());
  if (x == -1.0 && PyErr_Occurred()) throw pb::error_already_set();
  return x;
}

// One classify option from Python: None leaves the default (for t0, rate, tmin and
// stop_fraction: the model's own schedule); a float option stores the C++ cast of the value.
void set_from_python(mrf::ClassifyValues& values, const mrf::ClassifyOption& o, pb::handle v) {
  if (v.is_none()) return;
  if (o.is_text()) {
    if (!pb::isinstance<pb::str>(v))
      bad_argument(o.name, "must be a string, got " + pb::repr(v).cast<std::string>());
    mrf::set_option(values, o, v.cast<std::string>());  // std::invalid_argument: ValueError
  } else {
    mrf::set_option(values, o, number_arg(o, v));
  }
}

// backend, device, max_points: TypeError naming the argument for a value of another type.
template <class T>
T cast_arg(const std::string& name, pb::handle v, const char* expected) {
  try {
    return v.cast<T>();
  } catch (const pb::cast_error&) {
    throw pb::type_error(name + ": expected " + expected + ", got " +
                         pb::repr(v).cast<std::string>());
  }
}

// TerrainClassifier's arguments, by position (kPositional) or keyword.
struct ClassifierArgs {
  mrf::ClassifyValues values;
  sensors::SensorSetup sensor;  // sensor, sensor_height, sensor_tilt (the CLI's --sensor flags)
  std::string backend = "auto";
  std::optional<int> device;
  std::optional<size_t> max_points;
  bool temporal = false;      // fuse each scan with the earlier ones (classify(points, pose=T))
  bool carry_labels = false;  // with temporal: the previous labels as a prior (label_carry.h)
};

ClassifierArgs classifier_args(const pb::args& args, const pb::kwargs& kwargs) {
  const size_t positional = std::size(kPositional);
  if (args.size() > positional)
    throw pb::type_error("TerrainClassifier() takes at most " + std::to_string(positional) +
                         " positional arguments (" + std::to_string(args.size()) + " given)");
  pb::dict all;
  for (size_t k = 0; k < args.size(); ++k) all[kPositional[k]] = args[k];
  for (auto [key, value] : kwargs) {
    if (all.contains(key))
      throw pb::type_error("TerrainClassifier() got multiple values for argument '" +
                           pb::str(key).cast<std::string>() + "'");
    all[key] = value;
  }
  ClassifierArgs a;
  for (auto [key, value] : all) {
    const std::string name = pb::str(key);
    if (name == "backend") {
      a.backend = cast_arg<std::string>(name, value, "a string");
    } else if (name == "device") {
      if (!value.is_none()) a.device = cast_arg<int>(name, value, "an int or None");
    } else if (name == "temporal") {
      a.temporal = cast_arg<bool>(name, value, "a bool");
    } else if (name == "carry_labels") {
      a.carry_labels = cast_arg<bool>(name, value, "a bool");
    } else if (name == "max_points") {
      if (!value.is_none()) a.max_points = cast_arg<size_t>(name, value, "an int >= 0 or None");
    } else if (name == "sensor") {
      if (!value.is_none()) a.sensor.sensor = cast_arg<std::string>(name, value, "a string");
    } else if (name == "sensor_height") {
      if (!value.is_none()) a.sensor.height_m = cast_arg<double>(name, value, "a number or None");
    } else if (name == "sensor_tilt") {
      if (!value.is_none()) {
        auto t = cast_arg<std::vector<double>>(name, value, "(roll, pitch) in degrees or None");
        if (t.size() != 2) bad_argument(name, "must be (roll, pitch) in degrees");
        a.sensor.roll_deg = t[0], a.sensor.pitch_deg = t[1];
      }
    } else if (const mrf::ClassifyOption* o = mrf::find_classify_option(name)) {
      set_from_python(a.values, *o, value);
    } else {
      throw pb::type_error("TerrainClassifier() got an unexpected keyword argument '" + name + "'");
    }
  }
  try {
    a.sensor.validate();
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const size_t colon = what.find(':');
    bad_argument(what.substr(0, colon), what.substr(colon + 2));
  }
  return a;
}

// A NumPy array over `v`'s own storage (no copy): the vector moves into a capsule that frees it
// when the array is collected. The classifier reuses its result buffers between scans, so the
// one copy out of them (under its lock) is needed; this saves the second one.
template <typename T>
pb::array_t<T> owning_array(std::vector<T>&& v, std::vector<pb::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(v));
  pb::capsule free_it(owned, [](void* q) { delete static_cast<std::vector<T>*>(q); });
  return pb::array_t<T>(std::move(shape), owned->data(), free_it);
}

// classify()'s posterior keywords: how many sweeps and at which temperature (0: the schedule's
// last), checked as the CLI's --posterior-sweeps / --posterior-temperature; ValueError naming
// the keyword for a bad value or for either one without posterior=True.
struct PosteriorArgs {
  int sweeps = 0;  // 0: no posterior asked for
  float temperature = 0.0f;
};

PosteriorArgs posterior_args(bool posterior, pb::handle sweeps, pb::handle temperature) {
  if (!posterior) {
    if (!sweeps.is_none()) bad_argument("posterior_sweeps", "is for posterior=True");
    if (!temperature.is_none()) bad_argument("posterior_temperature", "is for posterior=True");
    return {};
  }
  PosteriorArgs a{32, 0.0f};  // the CLI's defaults
  if (!sweeps.is_none()) {
    if (!pb::isinstance<pb::int_>(sweeps) || pb::isinstance<pb::bool_>(sweeps))
      bad_argument("posterior_sweeps", "must be an int");
    const long long k = sweeps.cast<long long>();
    if (k < 1 || k > 10000) bad_argument("posterior_sweeps", "must be in 1..10000");
    a.sweeps = int(k);
  }
  if (!temperature.is_none()) {
    if (!pb::isinstance<pb::float_>(temperature) && !pb::isinstance<pb::int_>(temperature))
      bad_argument("posterior_temperature", "must be a number");
    const double t = temperature.cast<double>();
    if (!(t >= 0.0 && t <= 1e6)) bad_argument("posterior_temperature", "must be in 0..1e6");
    a.temperature = float(t);
  }
  return a;
}

struct ScanResult {
  pb::array_t<uint8_t> labels;
  pb::object point_labels = pb::none();  // (N,) uint8 with classify(..., point_labels=True)
  pb::object posterior = pb::none();     // (rows, cols, 3) float32 with posterior=True
  pb::dict cells, timings, frame;
  int sweeps = 0;
  size_t points = 0;
};

class Classifier {
 public:
  explicit Classifier(const ClassifierArgs& a) : model_name_(a.values.model) {
    tune_heap_for_long_run();  // a classifier lives for a stream of scans: no heap creep
    if (!grid::is_builtin_model_name(model_name_)) require_file(model_name_);
    try {
      model_ = grid::class_model_named(model_name_);
    } catch (const std::runtime_error& e) {
      bad_argument("model", e.what());
    }
    o_ = mrf::classifier_options(a.values, model_);  // std::invalid_argument: ValueError
    if (a.max_points && *a.max_points == 0) bad_argument("max_points", "must be > 0");
    o_.max_points = a.max_points.value_or(mrf::kFirstMaxPoints);
    o_.sensor = a.sensor;
    choice_ = choose(a.backend, a.device);  // every Vulkan device runs the grid (MomentPath)
    if (a.carry_labels && !a.temporal) bad_argument("carry_labels", "needs temporal=True");
    if (a.temporal)
      fusion_ = std::make_unique<temporal::TemporalFusion>(temporal::TemporalOptions{}, o_.grid);
    if (a.carry_labels)  // as `classify --temporal --carry-labels` (its defaults)
      carry_ = std::make_unique<temporal::LabelCarry>(temporal::LabelCarryOptions{}, o_.grid);
    // "auto" with a Vulkan context: the CLI's measured choice (host/mrf/auto_path.h) for a
    // stream of scans, decided on the first classify(); "vulkan" forces it, no context: the CPU.
    measure_ = a.backend == "auto" && choice_.context;
    auto_ = a.backend == "auto";
    build();
  }

  // A 4 x 4 sensor-to-world pose (any real dtype, bottom row 0 0 0 1, rigid); ValueError else.
  static io::Pose pose_arg(pb::handle v) {
    pb::array_t<double, pb::array::c_style | pb::array::forcecast> a;
    try {
      a = v.cast<pb::array_t<double, pb::array::c_style | pb::array::forcecast>>();
    } catch (const pb::cast_error&) {
      bad_argument("pose", "must be a 4 x 4 array");
    }
    if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
      bad_argument("pose", "must be a 4 x 4 array");
    const double* m = a.data();
    if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
      bad_argument("pose", "the bottom row must be 0 0 0 1");
    io::Pose p;
    std::copy(m, m + 12, p.m.begin());
    if (std::string why = io::rigid_error(p); !why.empty()) bad_argument("pose", why);
    return p;
  }

  ScanResult classify(pb::handle points_obj, bool point_labels, bool posterior,
                      pb::handle posterior_sweeps, pb::handle posterior_temperature,
                      pb::handle pose_obj) {
    PointsArg pts = points_arg(points_obj);
    const PosteriorArgs post = posterior_args(posterior, posterior_sweeps, posterior_temperature);
    if (!fusion_ && !pose_obj.is_none())
      bad_argument("pose", "needs TerrainClassifier(temporal=True)");
    if (fusion_ && pose_obj.is_none())
      bad_argument("pose", "a temporal classifier needs each scan's pose (pose=T, 4 x 4)");
    const io::Pose pose = fusion_ ? pose_arg(pose_obj) : io::Pose{};
    // The lock is taken with the GIL released (else a second thread waiting for it would hold
    // the GIL that the first needs to return), and the result is copied out before it is let go.
    std::vector<uint8_t> labels, per_point;
    std::vector<float> per_cell;  // posterior: rows x cols x 3
    int rows = 0, cols = 0, sweeps = 0;
    std::array<size_t, 4> cells{};
    mrf::ScanTimings t;
    sensors::ScanFrame frame;
    bool levelled = false;
    {
      pb::gil_scoped_release release;
      std::lock_guard<std::mutex> hold(lock_);
      // temporal: the scan, then the earlier scans' points in its frame (host/temporal).
      const std::span<const io::Point> input =
          fusion_ ? fusion_->fuse(pts.points, pose) : pts.points;
      const bool grow = input.size() > o_.max_points;
      // A bigger scan than the buffers hold: make them once for the next power of two; the
      // first call that asks for point labels adds their pass once (later calls keep it).
      if (grow) o_.max_points = std::bit_ceil(input.size());
      // Likewise the posterior pass, remade when the sweeps or temperature asked for differ.
      const bool new_posterior = posterior && (o_.posterior_sweeps != post.sweeps ||
                                               o_.posterior_temperature != post.temperature);
      if (grow || (point_labels && !o_.point_labels) || new_posterior) {
        o_.point_labels |= point_labels;
        if (new_posterior) o_.posterior_sweeps = post.sweeps;
        if (new_posterior) o_.posterior_temperature = post.temperature;
        build_locked();
      }
      const mrf::ScanResult& res = impl_->classify(input);
      settle();
      // carry_labels: cells without own returns take their world cell's remembered label.
      const std::span<const uint8_t> out =
          carry_ ? carry_->apply(res.labels, res.rows, res.cols, pts.points, pose) : res.labels;
      labels.assign(out.begin(), out.end());
      if (point_labels)  // the scan's own points lead the input
        per_point.assign(res.point_labels.begin(), res.point_labels.begin() + pts.points.size());
      if (posterior) per_cell.assign(res.posterior.begin(), res.posterior.end());
      rows = res.rows, cols = res.cols, sweeps = res.sweeps.sweeps;
      cells = res.cells;
      if (carry_) {  // counted again: the carry changed labels
        cells = {};
        for (uint8_t l : labels) ++cells[l < 4 ? l : 3];
      }
      t = res.timings;
      frame = res.frame;
      levelled = res.levelled;
    }
    ScanResult r;
    r.points = pts.points.size();
    r.labels = owning_array(std::move(labels), {pb::ssize_t(rows), pb::ssize_t(cols)});
    if (point_labels) {
      const auto n = pb::ssize_t(per_point.size());
      r.point_labels = owning_array(std::move(per_point), {n});
    }
    if (posterior)
      r.posterior = owning_array(std::move(per_cell), {pb::ssize_t(rows), pb::ssize_t(cols), 3});
    const char* names[4] = {"road", "rough", "obstacle", "unknown"};
    for (int c = 0; c < 4; ++c) r.cells[names[c]] = cells[c];
    r.sweeps = sweeps;
    r.timings["upload"] = t.upload_ms;
    r.timings["cell_features"] = t.features_ms;
    r.timings["feature_energy"] = t.energy_ms;
    r.timings["gibbs_sweeps"] = t.sweeps_ms;
    r.timings["download"] = t.download_ms;
    if (point_labels) r.timings["point_labels"] = t.point_labels_ms;
    if (posterior) r.timings["gibbs_posterior"] = t.posterior_ms;
    r.timings["sensor"] = t.sensor_ms;
    r.timings["ground_plane"] = t.plane_ms;
    r.timings["classify"] = t.total_ms;
    r.frame["sensor"] = frame.sensor ? pb::object(pb::str(frame.sensor->name)) : pb::none();
    r.frame["height_m"] = frame.height_m;
    r.frame["roll_deg"] = frame.roll_deg;
    r.frame["pitch_deg"] = frame.pitch_deg;
    r.frame["fallback"] = frame.fallback;
    r.frame["levelled"] = levelled;
    return r;
  }

  // The path that classifies: "undecided" until the first classify() where auto measures.
  std::string backend() const {
    return impl_->choice().choice == "undecided" ? "undecided" : choice_.backend;
  }
  const std::string& device() const { return choice_.device; }
  // backend="auto": {choice, reason, measured, cpu_ms, vulkan_ms, vulkan_setup_ms} as the CLI's
  // --json `auto` (a GPU: Vulkan, unmeasured; no Vulkan: the CPU); None for a forced backend.
  pb::object auto_choice() const {
    if (!auto_) return pb::none();
    const mrf::PathChoice& c = impl_->choice();
    pb::dict d;
    d["choice"] = c.choice;
    d["reason"] = c.reason;
    d["measured"] = c.measured;
    if (c.cpu_ms >= 0) d["cpu_ms"] = c.cpu_ms;
    if (c.vulkan_ms >= 0) d["vulkan_ms"] = c.vulkan_ms;
    if (c.vulkan_setup_ms >= 0) d["vulkan_setup_ms"] = c.vulkan_setup_ms;
    return d;
  }
  const std::string& model() const { return model_name_; }
  size_t max_points() const { return o_.max_points; }
  double setup_ms() const { return setup_ms_; }
  float cell() const { return o_.grid.cell_m; }
  std::string sweep_kernel() const { return impl_->classifier().sweep_kernel(); }

 private:
  void build() {
    pb::gil_scoped_release release;
    build_locked();
  }
  void build_locked() {
    auto t0 = std::chrono::steady_clock::now();
    if (impl_) {
      impl_->rebuild(o_);  // bigger buffers or the point-label pass, on the path in use
    } else {
      impl_ =
          std::make_unique<mrf::AutoPathClassifier>(choice_.context.get(), model_, o_, 0, measure_);
    }
    setup_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }

  // Once the first scan settled auto's choice, backend and device name the chosen path.
  void settle() {
    if (auto_ && impl_->choice().choice == "cpu") choice_.backend = choice_.device = "cpu";
  }

  std::string model_name_;
  grid::ClassModel model_;
  mrf::ClassifierOptions o_;
  bool measure_ = false;  // backend="auto" with a Vulkan context (measured on a CPU-type one)
  bool auto_ = false;     // backend="auto"
  BackendChoice choice_;  // declared before impl_: the classifier goes first
  std::unique_ptr<mrf::AutoPathClassifier> impl_;
  std::unique_ptr<temporal::TemporalFusion> fusion_;  // temporal=True
  std::unique_ptr<temporal::LabelCarry> carry_;       // carry_labels=True
  std::mutex lock_;
  double setup_ms_ = 0;
};

// The default as a Python value: str, float or int by the option's type.
pb::object default_value(const mrf::ClassifyOption& o, const std::string& text) {
  if (o.is_text()) return pb::str(text);
  if (o.is_integer()) return pb::int_(std::stoll(text));
  return pb::float_(std::stod(text));
}

const char* type_name(const mrf::ClassifyOption& o) {
  return o.is_text() ? "str" : o.is_integer() ? "int" : "float";
}

pb::list classify_options_list() {
  pb::list out;
  for (const auto& o : mrf::classify_options()) {
    pb::dict d;
    d["name"] = o.name;
    d["flag"] = o.flag();
    d["type"] = type_name(o);
    d["default"] = default_value(o, o.default_text);
    pb::list choices;
    for (const auto& c : o.choices) choices.append(default_value(o, c));
    d["choices"] = choices;
    d["min"] = o.min;
    d["max"] = o.max;
    d["min_exclusive"] = o.min_exclusive;
    d["allowed"] = o.allowed();
    d["help"] = o.help;
    d["schedule"] = o.schedule;
    out.append(d);
  }
  return out;
}

// `text` after `lead`, wrapped at 96 columns with the following lines indented by `indent`.
std::string wrapped(const std::string& lead, const std::string& text, size_t indent) {
  constexpr size_t kWidth = 96;
  std::string out = lead;
  size_t column = lead.size();
  bool line_empty = true;  // nothing written after the lead or the indent yet
  std::istringstream words(text);
  for (std::string word; words >> word;) {
    if (!line_empty && column + 1 + word.size() > kWidth) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
      line_empty = true;
    }
    if (!line_empty) {
      out += ' ';
      ++column;
    }
    out += word;
    column += word.size();
    line_empty = false;
  }
  return out + "\n";
}

// "  name           text", the text in a column of its own.
std::string doc_row(const std::string& name, const std::string& text) {
  constexpr size_t kColumn = 17;
  const size_t pad = name.size() + 3 <= kColumn ? kColumn - 2 - name.size() : 1;
  return wrapped("  " + name + std::string(pad, ' '), text, kColumn);
}

std::string quoted_default(const mrf::ClassifyOption& o) {
  return o.is_text() ? "\"" + o.default_text + "\"" : o.default_text;
}

std::string option_doc(const mrf::ClassifyOption& o) {
  std::string d =
      o.schedule ? "None: the model's own schedule, else " + o.default_text : quoted_default(o);
  std::string text = o.help + " (default " + d;
  if (!o.allowed().empty()) text += "; " + o.allowed();
  return doc_row(o.name, text + ")");
}

// The class's docstring: the signature and one row per classify option from the table.
std::string classifier_doc() {
  std::string args;
  for (const char* name : kPositional)
    if (const mrf::ClassifyOption* o = mrf::find_classify_option(name))
      args += name + ("=" + quoted_default(*o)) + ", ";
  args +=
      "backend=\"auto\", device=None, *, sensor=\"auto\", sensor_height=None, sensor_tilt=None, ";
  for (const auto& o : mrf::classify_options()) {
    if (std::find(std::begin(kPositional), std::end(kPositional), o.name) != std::end(kPositional))
      continue;
    args += o.name + "=" + (o.schedule ? "None" : quoted_default(o)) + ", ";
  }
  const std::string sig = wrapped(
      "TerrainClassifier(", args + "max_points=None, temporal=False, carry_labels=False)", 18);
  std::string doc = sig + R"doc(
Pipeline A: a lidar scan to a sensor-centred grid of road / rough / obstacle / unknown cells
(cell features, the class model's feature energy, then annealed Gibbs sweeps of a Potts MRF).

Build one and reuse it: the constructor creates the device context, every pipeline and buffer
and runs one synthetic scan (a few hundred ms); classify() then costs only the scan's work.

Arguments: the `vkterrain classify` options by the same names, defaults and ranges
(vkterrain.classify_options() lists them), then backend, device and max_points. None leaves an
option at its default; t0, rate, tmin and stop_fraction all None take the model's own annealing
schedule where it has one, as `vkterrain classify` does without those flags.
)doc";
  for (const auto& o : mrf::classify_options()) doc += option_doc(o);
  doc += doc_row("sensor",
                 "the lidar: \"auto\" (default: told from each scan) or a name of "
                 "the sensor table (vkterrain classify --sensor)");
  doc += doc_row("sensor_height",
                 "the sensor's height above the ground, m (None: estimated per scan)");
  doc += doc_row("sensor_tilt",
                 "(roll, pitch) against the ground, degrees (None: estimated per scan)");
  doc += doc_row("backend",
                 "\"auto\" (a GPU: Vulkan; a CPU-type Vulkan device such as lavapipe: the faster "
                 "path measured on the first scan, as `vkterrain classify --backend auto` does on "
                 "a stream of scans, the reason in .auto; no Vulkan: the CPU with a "
                 "RuntimeWarning), \"vulkan\" or \"cpu\" (the CPU reference: same labels)");
  doc += doc_row("device",
                 "Vulkan device index (vkterrain.devices()); None: VKTERRAIN_DEVICE or the best");
  doc += doc_row("max_points", "points the buffers are made for (default " +
                                   std::to_string(mrf::kFirstMaxPoints) +
                                   "); a bigger scan remakes them once, for the next power of two");
  doc += doc_row("temporal",
                 "True: terrain over a drive, each classify(points, pose=T) fuses the earlier "
                 "scans' points through the poses (host/temporal/README.md)");
  doc += doc_row("carry_labels",
                 "with temporal=True, True: the previous labels as a prior, as `vkterrain "
                 "classify --temporal --carry-labels` (host/temporal/label_carry.h)");
  return doc + R"doc(
Raises ValueError naming a bad argument, TypeError for an unknown one, FileNotFoundError for a
missing model file and RuntimeError carrying the Vulkan error when the device fails. One
classifier serves one thread at a time (calls from several threads take turns); the GIL is
released while it works, so classifiers on several devices run in parallel.

Example:
    clf = vkterrain.TerrainClassifier(model="sim", backend="cpu")
    result = clf.classify(vkterrain.read_points("scan.bin"))
    result.labels          # (200, 200) uint8
)doc";
}

}  // namespace

void register_classifier(pb::module_& m) {
  pb::class_<ScanResult>(m, "ScanResult",
                         "One scan's terrain grid, returned by TerrainClassifier.classify().\n\n"
                         "Every attribute owns its memory (nothing changes on the next call).")
      .def_readonly("labels", &ScanResult::labels,
                    "(rows, cols) uint8 class ids: 0 road, 1 rough, 2 obstacle, 3 unknown. Row 0 "
                    "is ahead\nof the sensor, column 0 on its left (host/grid/README.md).")
      .def_readonly("point_labels", &ScanResult::point_labels,
                    "(N,) uint8 per input point, in input order, with classify(..., "
                    "point_labels=True), else None:\n0 road, 1 rough, 2 obstacle, 3 overhead, 4 "
                    "outside the grid, 255 invalid\n(host/mrf/point_labels.h)")
      .def_readonly("posterior", &ScanResult::posterior,
                    "(rows, cols, 3) float32 with classify(..., posterior=True), else None: per "
                    "cell the fraction\nof the posterior sweeps in which it was road, rough, "
                    "obstacle (NaN in unknown cells;\nthe CLI's posterior.npy, "
                    "host/mrf/README.md \"Posterior counts\")")
      .def_readonly("cells", &ScanResult::cells,
                    "cells per class: {road, rough, obstacle, unknown}")
      .def_readonly("sweeps", &ScanResult::sweeps, "Gibbs sweeps run (fewer with stop_fraction)")
      .def_readonly("timings", &ScanResult::timings,
                    "milliseconds: upload, cell_features, feature_energy, gibbs_sweeps, download\n"
                    "(GPU passes from timestamps) and classify (the whole call in C++)")
      .def_readonly("points", &ScanResult::points, "points classified")
      .def_readonly("frame", &ScanResult::frame,
                    "the sensor and ground plane used: {sensor (None: no known sensor), height_m,\n"
                    "roll_deg, pitch_deg, fallback, levelled} (host/sensors/scan_frame.h)")
      .def("__repr__", [](const ScanResult& r) -> std::string {
        return "<ScanResult " + std::to_string(r.labels.shape(0)) + " x " +
               std::to_string(r.labels.shape(1)) + " cells, " + std::to_string(r.sweeps) +
               " sweeps, " + pb::repr(r.cells).cast<std::string>() + ">";
      });

  static const std::string doc = classifier_doc();
  pb::class_<Classifier>(m, "TerrainClassifier", doc.c_str())
      .def(pb::init([](const pb::args& args, const pb::kwargs& kwargs) {
        return std::make_unique<Classifier>(classifier_args(args, kwargs));
      }))
      .def("classify", &Classifier::classify, pb::arg("points"), pb::kw_only(),
           pb::arg("point_labels") = false, pb::arg("posterior") = false,
           pb::arg("posterior_sweeps") = pb::none(), pb::arg("posterior_temperature") = pb::none(),
           pb::arg("pose") = pb::none(), R"doc(
Classifies one scan.

pose: with TerrainClassifier(temporal=True), the scan's 4 x 4 sensor-to-world pose (rigid,
bottom row 0 0 0 1): the scan is classified with the points of the earlier scans moved into
its frame (host/temporal/README.md); labels stay in the scan's own grid. Scans in drive order.

point_labels=True also labels every point (ScanResult.point_labels); the first such call
adds that pass to the classifier once.

posterior=True also returns ScanResult.posterior, (rows, cols, 3) float32: how often each cell
was road, rough, obstacle over posterior_sweeps (default 32) more sweeps after the schedule at
posterior_temperature (default 0: the schedule's last; 3 is better calibrated on real scans),
on a copy of the labels (the labels are the same with or without it). The CLI's posterior.npy.
The first such call (or one with other sweeps or temperature) adds that pass once; later calls
run it too (it costs about 4x the schedule's sweeps on the CPU).

points: (N, 4) float32 x, y, z, intensity (used in place, no copy, when C-contiguous) or
(N, 3) float32 x, y, z (one copy, intensity 0), metres in the sensor frame. A wrong dtype or
shape, an empty array or a NaN/Inf raises ValueError naming `points`. Returns a ScanResult.
)doc")
      .def_property_readonly("backend", &Classifier::backend,
                             "\"vulkan\" or \"cpu\": the path that classifies (\"undecided\" "
                             "before the first classify() where backend=\"auto\" measures)")
      .def_property_readonly("auto", &Classifier::auto_choice,
                             "backend=\"auto\": a dict of what it chose and why (choice, reason, "
                             "measured, cpu_ms, vulkan_ms, vulkan_setup_ms: "
                             "the CLI's --json `auto`); None otherwise")
      .def_property_readonly("device", &Classifier::device, "the device's name, or \"cpu\"")
      .def_property_readonly("model", &Classifier::model, "the model's name or path")
      .def_property_readonly("cell", &Classifier::cell, "cell side in metres")
      .def_property_readonly("max_points", &Classifier::max_points, "points the buffers hold")
      .def_property_readonly("sweep_kernel", &Classifier::sweep_kernel,
                             "the Vulkan sweeps' shader in use (gibbs_chromatic, gibbs_tiled; "
                             "sweep_kernel=\"auto\" resolved), or \"cpu\"")
      .def_property_readonly("setup_ms", &Classifier::setup_ms,
                             "milliseconds the last set-up of pipelines and buffers took")
      .def("__repr__", [](const Classifier& c) -> std::string {
        return "<TerrainClassifier model=" + c.model() + " backend=" + c.backend() + " device='" +
               c.device() + "'>";
      });
  m.def("classify_options", &classify_options_list, R"doc(
Pipeline A's classify options, the one table the CLI's `classify` and `bench scans` flags,
TerrainClassifier's keywords and `python3 -m vkterrain.batch` are made from.

Returns a list of dicts, in the CLI's order: name (the keyword), flag (the CLI's), type ("str",
"float" or "int"), default, choices (the only values allowed, or []), min, max and
min_exclusive (the range of a number), allowed (the range or choices in words), help, and
schedule (True for t0, rate, tmin, stop_fraction: given, they replace the model's own schedule).
)doc");
}

}  // namespace vkt::py
