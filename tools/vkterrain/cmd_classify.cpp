// Pipeline A's back half on the command line (host/mrf):
//   vkterrain classify SCAN --out DIR [...]     points -> labels.npy, labels.png, map.pgm/yaml
//   vkterrain eval --truth T.npy --labels L.npy confusion matrix, precision, recall
//   vkterrain demo [--out DIR]                   simulate a rural scan, classify, evaluate
//   vkterrain bench table1 [--frames N]          000 Table I and Fig. 4 (Markdown + SVG)
//   vkterrain bench quality [--seeds ...]        recall on simulated scans, models from other seeds
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <fstream>

#include "host/grid/class_model.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/mrf/evaluate.h"
#include "host/mrf/outputs.h"
#include "perf/repro/quality.h"
#include "perf/repro/table1.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

struct ClassifyArgs {
  std::string scan, model, out;
  float grid_size = 100.0f, cell = 0.5f, alpha = 0.8f;
  int sweeps = 100;
  float t0 = 3.0f, rate = 0.96f, tmin = 0.05f;
  double stop_fraction = 0.0;
  int neighbourhood = 8;
  std::string schedule = "chromatic";
  uint32_t seed = 1;
};

mrf::ClassifierOptions classifier_options(const ClassifyArgs& a, size_t points) {
  mrf::ClassifierOptions o;
  o.grid.size_m = a.grid_size;
  o.grid.cell_m = a.cell;
  o.mrf.alpha = a.alpha;
  o.mrf.neighbourhood = a.neighbourhood == 4 ? mrf::Neighbourhood::Four : mrf::Neighbourhood::Eight;
  o.mrf.update = a.schedule == "synchronous" ? mrf::Update::Synchronous : mrf::Update::Chromatic;
  o.mrf.schedule.t0 = a.t0;
  o.mrf.schedule.rate = a.rate;
  o.mrf.schedule.tmin = a.tmin;
  o.mrf.schedule.max_sweeps = a.sweeps;
  o.mrf.schedule.stop_fraction = a.stop_fraction;
  o.mrf.seed = a.seed;
  o.max_points = std::max<size_t>(1, points);
  if (!std::isfinite(a.alpha) || a.alpha < 0)
    throw std::runtime_error("--alpha must be a finite number >= 0");
  try {
    o.grid.validate();
    o.mrf.schedule.check();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad option: ") + e.what());
  }
  return o;
}

void record_timings(Profiler* p, const mrf::ScanTimings& t) {
  double now = p->now_ms();
  p->record("upload", now, t.upload_ms);
  p->record("cell_features", now, t.features_ms, "gpu");
  p->record("feature_energy", now, t.energy_ms, "gpu");
  p->record("gibbs_sweeps", now, t.sweeps_ms, "gpu");
  p->record("download", now, t.download_ms);
}

nlohmann::json result_json(const mrf::ScanResult& r, const mrf::OutputPaths& paths) {
  return {{"rows", r.rows},
          {"cols", r.cols},
          {"cells",
           {{"road", r.cells[0]},
            {"rough", r.cells[1]},
            {"obstacle", r.cells[2]},
            {"unknown", r.cells[3]}}},
          {"sweeps", r.sweeps.sweeps},
          {"timings_ms",
           {{"upload", r.timings.upload_ms},
            {"cell_features", r.timings.features_ms},
            {"feature_energy", r.timings.energy_ms},
            {"gibbs_sweeps", r.timings.sweeps_ms},
            {"download", r.timings.download_ms},
            {"classify", r.timings.total_ms}}},
          {"outputs",
           {{"labels_npy", paths.npy},
            {"labels_png", paths.png},
            {"map_pgm", paths.pgm},
            {"map_yaml", paths.yaml}}}};
}

std::string summary_line(const mrf::ScanResult& r, size_t points, const Session& s,
                         const std::string& out) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%zu points -> %d x %d cells: road %zu, rough %zu, obstacle %zu, unknown %zu; %d "
                "sweeps; %.1f ms on %s (%s); wrote %s",
                points, r.rows, r.cols, r.cells[0], r.cells[1], r.cells[2], r.cells[3],
                r.sweeps.sweeps, r.timings.total_ms, s.device().c_str(), s.backend().c_str(),
                out.c_str());
  return buf;
}

void run_classify(const CommonOptions& co, const ClassifyArgs& a) {
  Session session(co);
  session.require_device(grid::cell_features_supported, grid::kCellFeaturesNeed);
  io::PointCloud cloud = io::read_point_cloud(a.scan);  // throws "<path>: ..." on bad files
  grid::ClassModel model =
      a.model.empty() ? grid::ClassModel::builtin() : grid::ClassModel::load(a.model);
  auto options = classifier_options(a, cloud.size());
  mrf::TerrainClassifier classifier(session.context(), model, options);
  const mrf::ScanResult& r = classifier.classify(cloud);
  record_timings(session.profiler(), r.timings);
  auto paths = mrf::write_label_outputs(a.out, r.labels, r.rows, r.cols, options.grid.cell_m);
  if (!co.json) std::printf("%s\n", summary_line(r, cloud.size(), session, a.out).c_str());
  nlohmann::json j = result_json(r, paths);
  j["points"] = cloud.size();
  session.finish(j);
}

std::vector<uint8_t> read_label_grid(const std::string& path, std::vector<size_t>& shape) {
  auto v = io::read_npy_as<uint8_t>(path, &shape);
  if (shape.size() != 2) throw std::runtime_error(path + ": expected a 2-D (rows, cols) array");
  for (uint8_t l : v) {
    if (l > 3) throw std::runtime_error(path + ": class id " + std::to_string(l) + " is not 0..3");
  }
  return v;
}

void run_eval(const CommonOptions& co, const std::string& truth_path,
              const std::string& labels_path) {
  Session session(co, false);
  std::vector<size_t> ts, ls;
  auto truth = read_label_grid(truth_path, ts);
  auto labels = read_label_grid(labels_path, ls);
  if (ts != ls) {
    throw std::runtime_error(labels_path + ": shape " + std::to_string(ls[0]) + " x " +
                             std::to_string(ls[1]) + " differs from the truth's " +
                             std::to_string(ts[0]) + " x " + std::to_string(ts[1]));
  }
  mrf::Evaluation e = mrf::evaluate_labels(truth, labels);
  if (!co.json) std::printf("%s", e.table().c_str());
  session.finish(e.to_json());
}

struct DemoArgs {
  std::string out = "vkterrain-demo", scene = "rural";
  uint64_t seed = 1;
};

void run_demo(const CommonOptions& co, const DemoArgs& a) {
  Session session(co);
  session.require_device(grid::cell_features_supported, grid::kCellFeaturesNeed);
  sim::ScanSimOptions so;
  so.scene = a.scene;
  so.seed = a.seed;
  sim::SimulatedScan scan;
  {
    Profiler::CpuScope t(session.profiler(), "simulate");
    scan = sim::simulate_scan(so);
  }
  mrf::ClassifierOptions o;
  o.max_points = scan.points.size();
  o.keep_ml_labels = true;
  mrf::TerrainClassifier classifier(session.context(), grid::ClassModel::builtin(), o);
  const mrf::ScanResult& r = classifier.classify(scan.points);
  record_timings(session.profiler(), r.timings);
  auto paths = mrf::write_label_outputs(a.out, r.labels, r.rows, r.cols, o.grid.cell_m);
  sim::write_simulated_scan(a.out, scan);
  mrf::Evaluation e = mrf::evaluate_labels(scan.truth, r.labels);
  mrf::Evaluation ml = mrf::evaluate_labels(scan.truth, r.ml_labels);
  if (!co.json) {
    std::printf(
        "vkterrain demo: simulated a %s scan (seed %llu, %zu points), classified it with the "
        "built-in model\n\n",
        a.scene.c_str(), (unsigned long long)a.seed, scan.points.size());
    std::printf("%s\n", e.table().c_str());
    std::printf(
        "per-cell maximum likelihood (no MRF): drivable recall %.1f %%, obstacle recall %.1f %%, "
        "accuracy %.1f %% over the observed cells\n",
        100 * ml.drivable_recall, 100 * ml.obstacle_recall, 100 * ml.observed_accuracy);
    std::printf("%s\n", summary_line(r, scan.points.size(), session, a.out).c_str());
    std::printf(
        "pictures: %s (labels), %s/truth.png (truth), %s + %s (ROS map); scan: %s/scan.bin, truth: "
        "%s/truth.npy\n",
        paths.png.c_str(), a.out.c_str(), paths.pgm.c_str(), paths.yaml.c_str(), a.out.c_str(),
        a.out.c_str());
  }
  nlohmann::json j = result_json(r, paths);
  j["evaluation"] = e.to_json();
  j["per_cell_ml"] = ml.to_json();
  j["scene"] = a.scene;
  j["seed"] = a.seed;
  session.finish(j);
}

struct Table1Args {
  int frames = 50;
  std::string svg = "table1.svg", markdown;
  std::vector<float> grids = {20, 40, 60, 80, 100};
  std::vector<std::string> algorithms = {"basic", "feature", "multicore", "vulkan"};
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  if (!f) throw std::runtime_error(path + ": cannot write");
}

void run_table1(const CommonOptions& co, const Table1Args& a) {
  Session session(co);
  session.require_device(grid::cell_features_supported, grid::kCellFeaturesNeed);
  mrf::Table1Options o;
  o.frames = a.frames;
  o.grids_m = a.grids;
  o.algorithms = a.algorithms;
  auto rows = mrf::run_table1(o, grid::ClassModel::builtin(), session.context());
  std::string device = session.device();
  std::string md = mrf::table1_markdown(rows, device);
  if (!a.svg.empty()) write_text(a.svg, mrf::table1_svg(rows, device));
  if (!a.markdown.empty()) write_text(a.markdown, md);
  if (!co.json) std::printf("%s\nplot: %s\n", md.c_str(), a.svg.empty() ? "(none)" : a.svg.c_str());
  nlohmann::json jr = nlohmann::json::array();
  for (const auto& r : rows) {
    jr.push_back({{"algorithm", r.algorithm},
                  {"scope", r.scope},
                  {"schedule", r.schedule},
                  {"grid_m", r.grid_m},
                  {"sweeps", r.sweeps},
                  {"frames", r.frames},
                  {"mean_ms", r.mean_ms},
                  {"std_ms", r.std_ms},
                  {"min_ms", r.min_ms},
                  {"max_ms", r.max_ms}});
  }
  session.finish({{"rows", jr}, {"svg", a.svg}});
}

struct QualityArgs {
  std::vector<std::string> scenes = {"urban", "rural", "forest"};
  std::vector<uint64_t> seeds = {1, 2, 3}, train_seeds = {1001, 1002};
  float grid_size = 100.0f, noise = 0.02f, alpha = 0.8f;
  bool shared_model = false, breakdown = false, no_min_count = false, one_sided = false,
       plain_model = false;
  std::string model;
  std::vector<std::string> features;
  std::vector<float> class_offset;
  bool no_drivable_prior = false;
  std::vector<std::string> splits, component_offsets;
};

void run_quality_bench(const CommonOptions& co, const QualityArgs& a) {
  Session session(co);
  session.require_device(grid::cell_features_supported, grid::kCellFeaturesNeed);
  mrf::QualityOptions o;
  o.scenes = a.scenes;
  o.seeds = a.seeds;
  o.train_seeds = a.train_seeds;
  o.model_per_scene = !a.shared_model;
  o.range_noise_m = a.noise;
  if (!a.features.empty()) o.features = a.features;
  o.classifier.grid.size_m = a.grid_size;
  o.classifier.mrf.alpha = a.alpha;
  o.classifier.min_count_rule = !a.no_min_count;
  o.classifier.one_sided_obstacle = a.one_sided;
  if (a.plain_model) {
    o.splits.clear();
    o.component_offsets = {};
  }
  if (!a.splits.empty()) o.splits.clear();
  if (!a.component_offsets.empty()) o.component_offsets = {};
  for (const auto& s : a.splits) {
    try {
      o.splits.push_back(grid::parse_component_split(s));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--split: ") + e.what());
    }
  }
  for (const auto& s : a.component_offsets) {  // CLASS:V1,V2,...
    try {
      auto [c, v] = grid::parse_band_offsets(s);
      o.component_offsets[size_t(c)] = v;
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("--component-offset: ") + e.what());
    }
  }
  if (!a.class_offset.empty()) {
    if (a.class_offset.size() != 3)
      throw std::runtime_error("--class-offset needs three numbers (road rough obstacle)");
    for (float v : a.class_offset)
      if (!std::isfinite(v)) throw std::runtime_error("--class-offset values must be finite");
    o.class_offset = std::array<float, 3>{a.class_offset[0], a.class_offset[1], a.class_offset[2]};
  }
  // --class-offset sets the offsets itself; the plain model has none
  o.drivable_prior = !a.no_drivable_prior && !o.class_offset && !a.plain_model;
  if (!std::isfinite(a.alpha) || a.alpha < 0)
    throw std::runtime_error("--alpha must be a finite number >= 0");
  if (!(a.noise >= 0 && a.noise < 1)) throw std::runtime_error("--noise must be in [0, 1) m");
  try {
    o.classifier.grid.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("bad option: ") + e.what());
  }
  for (uint64_t t : a.train_seeds)
    for (uint64_t s : a.seeds)
      if (s == t && a.model.empty())
        throw std::runtime_error("--seeds and --train-seeds share seed " + std::to_string(s));
  grid::ClassModel fixed;
  if (!a.model.empty())
    fixed = a.model == "builtin" ? grid::ClassModel::builtin() : grid::ClassModel::load(a.model);
  auto rows = mrf::run_quality(o, session.context(), a.model.empty() ? nullptr : &fixed);
  if (!co.json) {
    std::printf("quality on simulated %g m scans, seeds", a.grid_size);
    for (auto s : a.seeds) std::printf(" %llu", (unsigned long long)s);
    std::printf("; model: %s\n\n%s",
                a.model.empty() ? (a.shared_model ? "trained on all scenes" : "trained per scene")
                                : a.model.c_str(),
                mrf::quality_markdown(rows, a.breakdown).c_str());
  }
  session.finish({{"scenes", mrf::quality_json(rows)}});
}

}  // namespace

void register_classify_commands(CommandGroups& groups) {
  static CommonOptions classify_opts;
  static ClassifyArgs ca;
  CLI::App* c = groups.app->add_subcommand(
      "classify", "classify a scan into road/rough/obstacle/unknown cells (MRF, Gibbs sweeps)");
  c->add_option("SCAN", ca.scan, "point cloud: KITTI .bin, .pcd or .npy")->required();
  c->add_option("--model", ca.model, "class model JSON (default: the built-in model)");
  c->add_option("--grid-size", ca.grid_size, "grid side in metres")->capture_default_str();
  c->add_option("--cell", ca.cell, "cell side in metres")->capture_default_str();
  c->add_option("--alpha", ca.alpha, "weight of the feature energy (000 Eq. 1)")
      ->capture_default_str();
  c->add_option("--sweeps", ca.sweeps, "maximum number of sweeps")->capture_default_str();
  c->add_option("--t0", ca.t0, "start temperature")->capture_default_str();
  c->add_option("--rate", ca.rate, "geometric cooling rate per sweep")->capture_default_str();
  c->add_option("--tmin", ca.tmin, "end temperature (0: run all sweeps)")->capture_default_str();
  c->add_option("--stop-fraction", ca.stop_fraction,
                "stop once fewer than this fraction of cells change in a sweep (0: off)")
      ->capture_default_str();
  c->add_option("--neighbourhood", ca.neighbourhood, "8 or 4 neighbours")
      ->check(CLI::IsMember({4, 8}))
      ->capture_default_str();
  c->add_option("--schedule", ca.schedule,
                "chromatic (colours in turn) or synchronous (one snapshot per sweep)")
      ->check(CLI::IsMember({"chromatic", "synchronous"}))
      ->capture_default_str();
  c->add_option("--seed", ca.seed, "random seed (Philox key)")->capture_default_str();
  c->add_option("--out", ca.out, "output directory")->required();
  add_common_options(c, classify_opts);
  c->callback([] { run_classify(classify_opts, ca); });

  static CommonOptions eval_opts;
  static std::string truth, labels;
  CLI::App* e = groups.app->add_subcommand(
      "eval", "compare a label grid with the truth (confusion, precision, recall)");
  e->add_option("--truth", truth, "truth labels, uint8 .npy (rows, cols)")->required();
  e->add_option("--labels", labels, "labels to evaluate, uint8 .npy (rows, cols)")->required();
  add_common_options(e, eval_opts, false);
  e->callback([] { run_eval(eval_opts, truth, labels); });

  static CommonOptions demo_opts;
  static DemoArgs da;
  CLI::App* d = groups.app->add_subcommand(
      "demo", "simulate a rural scan, classify it, evaluate it and write the pictures");
  d->add_option("--out", da.out, "output directory")->capture_default_str();
  d->add_option("--scene", da.scene, "urban, rural or forest")
      ->check(CLI::IsMember({"urban", "rural", "forest"}))
      ->capture_default_str();
  d->add_option("--seed", da.seed, "scan seed")->capture_default_str();
  add_common_options(d, demo_opts);
  d->callback([] { run_demo(demo_opts, da); });

  static CommonOptions table_opts;
  static Table1Args ta;
  CLI::App* t = groups.bench->add_subcommand(
      "table1", "000 Table I: Basic, Feature, Multicore and Vulkan over 20-100 m grids");
  t->add_option("--frames", ta.frames, "simulated scans per configuration")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  t->add_option("--grids", ta.grids, "grid sizes in metres")->capture_default_str();
  t->add_option("--algorithms", ta.algorithms, "basic, feature, multicore, vulkan")
      ->check(CLI::IsMember({"basic", "feature", "multicore", "vulkan"}))
      ->capture_default_str();
  t->add_option("--svg", ta.svg, "SVG plot of the means (like 000 Fig. 4); empty: none")
      ->capture_default_str();
  t->add_option("--markdown", ta.markdown, "also write the Markdown table to this file");
  add_common_options(t, table_opts);
  t->callback([] { run_table1(table_opts, ta); });

  static CommonOptions quality_opts;
  static QualityArgs qa;
  CLI::App* q = groups.bench->add_subcommand(
      "quality", "recall of the MRF and of per-cell ML on simulated scans (issue 4 quality)");
  q->add_option("--scenes", qa.scenes, "scenes")
      ->check(CLI::IsMember({"urban", "rural", "forest"}))
      ->capture_default_str();
  q->add_option("--seeds", qa.seeds, "scan seeds evaluated")->capture_default_str();
  q->add_option("--train-seeds", qa.train_seeds, "scan seeds the models are trained on")
      ->capture_default_str();
  q->add_option("--grid-size", qa.grid_size, "grid side in metres")->capture_default_str();
  q->add_option("--noise", qa.noise, "range noise sigma in metres")->capture_default_str();
  q->add_option("--alpha", qa.alpha, "weight of the feature energy")->capture_default_str();
  q->add_option("--model", qa.model, "use this model (JSON, or 'builtin') instead of training");
  q->add_option("--features", qa.features,
                "features of the trained models (default: the grid's default model features and "
                "height_above_ground)");
  q->add_flag("--no-min-count", qa.no_min_count,
              "let every feature score sparse cells (no minimum-count rule)");
  q->add_flag("--one-sided-obstacle", qa.one_sided,
              "obstacle energy terms penalise only values below the obstacle mean");
  q->add_flag("--no-drivable-prior", qa.no_drivable_prior,
              "trained models without the road/rough prior (class offsets -log of each drivable "
              "class's training share)");
  q->add_option("--class-offset", qa.class_offset,
                "energy added to Ef per class (road rough obstacle) of every model used")
      ->expected(3);
  q->add_option("--split", qa.splits,
                "components of the trained models, CLASS:FEATURE:EDGE[,EDGE...] (repeatable; "
                "replaces the default "
                "road/rough/obstacle:count:4,30 and obstacle:height_above_ground:1)");
  q->add_flag("--plain-model", qa.plain_model,
              "trained models with one Gaussian per class and no offsets (000 Eq. 4 as is)");
  q->add_option("--component-offset", qa.component_offsets,
                "CLASS:V1,V2,...: energy added to the class's components in each point-count band "
                "of the trained models (repeatable)");
  q->add_flag("--shared-model", qa.shared_model,
              "one model trained on every scene instead of one per scene");
  q->add_flag("--breakdown", qa.breakdown,
              "also print obstacle recall by truth source and by point count");
  add_common_options(q, quality_opts);
  q->callback([] { run_quality_bench(quality_opts, qa); });
}

}  // namespace vkt::cli
