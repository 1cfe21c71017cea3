// SPDX-License-Identifier: Apache-2.0
// Pipeline A's back half on the command line (host/mrf):
//   vkterrain classify SCAN... --out DIR [...]  points -> labels.npy, labels.png, map.pgm/yaml
//                                                (many scans: classify_scans.h)
//   vkterrain demo [--out DIR]                   simulate a rural scan, classify, evaluate
// (`vkterrain bench table1` and `bench quality`: cmd_bench.cpp.)
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <filesystem>
#include <fstream>

#include "host/common/long_run.h"
#include "host/eval/evaluate.h"
#include "host/grid/class_model.h"
#include "host/grid/model_names.h"
#include "host/io/class_picture.h"
#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/mrf/atomic_outputs.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"
#include "host/mrf/outputs.h"
#include "host/mrf/point_picture.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "ros/bag/bag_io.h"
#include "tools/vkterrain/classify_flags.h"
#include "tools/vkterrain/classify_scans.h"
#include "tools/vkterrain/commands.h"
#include "tools/vkterrain/sensor_flags.h"
#include "tools/vkterrain/temporal_flags.h"

namespace vkt::cli {
namespace {

struct ClassifyArgs {
  std::vector<std::string> scans;
  std::string out;
  mrf::ClassifyValues values;  // the classify options (host/mrf/classify_options.h)
  bool point_labels = false;   // also point_labels.npy (host/mrf/point_labels.h)
  std::string point_picture;   // a bird's-eye PNG of the points by label (one scan)
  bool layers = false;         // ground_height, max_height, point_count, posterior .npy (outputs.h)
  int posterior_sweeps = 32;   // with --layers: the posterior counts' sweeps (gibbs.h)
  float posterior_temperature = 0;  // their temperature; 0: the schedule's last
  SensorFlags sensor;               // --sensor (sensor_flags.h), beside the table's options
  std::string topic;                // a bag's PointCloud2 topic (ros/bag/bag_io.h)
  TemporalRun drive;                // --temporal, --poses, --map-out (classify_scans.h)
  bool resume = false;              // many scans: skip those whose outputs are complete
};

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
          {"remission", r.remission},
          {"timings_ms",
           {{"upload", r.timings.upload_ms},
            {"cell_features", r.timings.features_ms},
            {"feature_energy", r.timings.energy_ms},
            {"gibbs_sweeps", r.timings.sweeps_ms},
            {"download", r.timings.download_ms},
            {"point_labels", r.timings.point_labels_ms},
            {"gibbs_posterior", r.timings.posterior_ms},
            {"sensor", r.timings.sensor_ms},
            {"ground_plane", r.timings.plane_ms},
            {"level", r.timings.level_ms},
            {"classify", r.timings.total_ms}}},
          {"outputs",
           {{"labels_npy", paths.npy},
            {"labels_png", paths.png},
            {"map_pgm", paths.pgm},
            {"map_yaml", paths.yaml},
            {"point_labels_npy", paths.point_labels},
            {"layers", paths.layers}}}};
}

// What the model did with remission, in one word for --json: "used", "left out" (a model with
// remission terms on a scan without remission) or "none" (a model without remission terms).
const char* remission_terms(const mrf::TerrainClassifier& c, const mrf::ScanResult& r) {
  return !c.uses_remission() ? "none" : r.remission ? "used" : "left out";
}

// One warning line where a model with remission terms met a scan without remission (read
// without it, or all zero or NaN): the labels then come from the other terms alone.
void warn_without_remission(const mrf::TerrainClassifier& c, const mrf::ScanResult& r,
                            const std::string& scan) {
  if (c.uses_remission() && !r.remission)
    std::fprintf(stderr,
                 "vkterrain: warning: %s has no remission (none read, or all zero or NaN): the "
                 "model's remission terms are left out\n",
                 scan.c_str());
}

// remission: what the model did with it (remission_terms).
std::string summary_line(const mrf::ScanResult& r, size_t points, const Session& s,
                         const std::string& out, const char* remission) {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "%zu points -> %d x %d cells: road %zu, rough %zu, obstacle %zu, unknown %zu; %d "
                "sweeps; remission terms %s; %.1f ms on %s (%s); wrote %s",
                points, r.rows, r.cols, r.cells[0], r.cells[1], r.cells[2], r.cells[3],
                r.sweeps.sweeps, remission, r.timings.total_ms, s.device().c_str(),
                s.backend().c_str(), out.c_str());
  return buf;
}

void run_classify(const CLI::App* app, const CommonOptions& co, const ClassifyArgs& a) {
  std::vector<ScanJob> jobs = expand_scans(a.scans);  // bad paths: exit 2, before any set-up
  const bool bag = std::any_of(jobs.begin(), jobs.end(),
                               [](const ScanJob& j) { return ros::is_bag_path(j.path); });
  if (bag) {
    try {
      jobs = ros::expand_bags(jobs, a.topic);  // one job a cloud of --topic
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("SCAN", e.what());
    }
  } else if (!a.topic.empty()) {
    throw CLI::ValidationError("--topic", "--topic is for a ROS bag input (BAG.bag)");
  }
  const bool many =
      a.drive.on || a.scans.size() > 1 || std::filesystem::is_directory(a.scans[0]) || bag;
  if (a.resume && !many)
    throw CLI::ValidationError("--resume",
                               "resumes a run of many scans: give several scans or a "
                               "directory");
  if (a.resume && a.drive.on)
    throw CLI::ValidationError("--resume",
                               "--resume and --temporal: a drive fuses every scan before the "
                               "current one, so none can be skipped");
  if (many) tune_heap_for_long_run();  // before the context: its set-up blocks too
  Session session(co, true, jobs.size());
  grid::ClassModel model = grid::class_model_named(a.values.model);
  mrf::ClassifierOptions options = classify_flag_options(app, a.values, model);
  // The ground layer and the picture come from the point-label pass.
  options.point_labels = a.point_labels || a.layers || !a.point_picture.empty();
  if (app->count("--posterior-sweeps") && !a.layers)
    throw CLI::ValidationError("--posterior-sweeps", "--posterior-sweeps is for --layers");
  if (app->count("--posterior-temperature") && !a.layers)
    throw CLI::ValidationError("--posterior-temperature",
                               "--posterior-temperature is for --layers");
  options.posterior_sweeps = a.layers ? a.posterior_sweeps : 0;
  options.posterior_temperature = a.posterior_temperature;
  if (!a.drive.on &&
      (!a.drive.poses.empty() || !a.drive.map_out.empty() || !a.drive.fused_out.empty()))
    throw CLI::ValidationError("--poses, --map-out and --fused-out need --temporal");
  if (!a.drive.on && a.drive.carry_labels)
    throw CLI::ValidationError("--carry-labels", "--carry-labels needs --temporal");
  if (!a.drive.on && app->count("--odom-frame"))
    throw CLI::ValidationError("--odom-frame", "--odom-frame is for --temporal with a bag");
  apply_own_model(a.drive, options);
  if (many) {
    if (!a.point_picture.empty())
      throw std::runtime_error("--point-picture draws one scan: give one scan file");
    classify_scans(session, model, options, jobs, a.out, a.sensor, a.layers, a.drive,
                   a.resume);  // DIR/<stem>/
    return;
  }
  // One scan file: its outputs go into DIR itself.
  const std::string& scan = a.scans[0];
  io::Scan read = io::read_scan(scan);  // throws "<path>: ..." on bad files; drops no-returns
  const io::RemissionScale remission = io::normalise_remission(read.points, read.reflectivity);
  const io::PointCloud& cloud = read.points;
  options.max_points = std::max<size_t>(1, cloud.size());
  options.sensor = a.sensor.setup();
  mrf::AutoPathClassifier classifier(session.context(), model, options, 1, session.auto_measured());
  const mrf::ScanResult& r = classifier.classify(cloud, read.ring);
  session.settle_auto(classifier.choice());
  record_timings(session.profiler(), r.timings);
  const mrf::CellLayers layers =
      a.layers ? mrf::cell_layers(cloud, r.ground_height, options.grid, r.posterior)
               : mrf::CellLayers{};
  auto paths = mrf::write_label_outputs_atomic(a.out, r.labels, r.rows, r.cols, options.grid.cell_m,
                                               r.point_labels, a.layers ? &layers : nullptr);
  if (!a.point_picture.empty())
    io::write_png(a.point_picture, mrf::point_label_picture(cloud, r.point_labels, options.grid));
  if (!co.json)
    std::printf("%s\n", summary_line(r, cloud.size(), session, a.out,
                                     remission_terms(classifier.classifier(), r))
                            .c_str());
  warn_without_remission(classifier.classifier(), r, scan);
  nlohmann::json j = result_json(r, paths);
  j["points"] = cloud.size();
  j["remission_terms"] = remission_terms(classifier.classifier(), r);
  j["dropped"] = read.no_returns;
  j["remission_scale"] = remission_report(remission);
  j["sweep_kernel"] = classifier.classifier().sweep_kernel();
  j["sensor"] = sensor_report(a.sensor, r.frame);
  j["ground_plane"] = ground_plane_report(a.sensor, r.frame);
  j["levelled"] = r.levelled;
  session.finish(j);
}

struct DemoArgs {
  std::string out = "vkterrain-demo", scene = "rural";
  uint64_t seed = 1;
};

void run_demo(const CommonOptions& co, const DemoArgs& a) {
  Session session(co, true, 1);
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
  mrf::AutoPathClassifier classifier(session.context(), grid::ClassModel::builtin(), o, 1,
                                     session.auto_measured());
  const mrf::ScanResult& r = classifier.classify(scan.points);
  session.settle_auto(classifier.choice());
  record_timings(session.profiler(), r.timings);
  auto paths = mrf::write_label_outputs(a.out, r.labels, r.rows, r.cols, o.grid.cell_m);
  sim::write_simulated_scan(a.out, scan);
  // The picture to look at first: truth and labels side by side, one legend.
  const std::string compare = a.out + "/compare.png";
  std::array<io::ClassGrid, 2> both{io::ClassGrid{scan.truth, scan.rows, scan.cols, "truth"},
                                    io::ClassGrid{r.labels, r.rows, r.cols, "labels"}};
  io::write_class_picture(compare, both);
  eval::Evaluation e = eval::evaluate_labels(scan.truth, r.labels);
  eval::Evaluation ml = eval::evaluate_labels(scan.truth, r.ml_labels);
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
    std::printf("%s\n", summary_line(r, scan.points.size(), session, a.out,
                                     remission_terms(classifier.classifier(), r))
                            .c_str());
    std::printf(
        "pictures: %s (truth | labels), %s (labels), %s/truth.png (truth), %s + %s (ROS map); "
        "scan: %s/scan.bin, truth: %s/truth.npy\n",
        compare.c_str(), paths.png.c_str(), a.out.c_str(), paths.pgm.c_str(), paths.yaml.c_str(),
        a.out.c_str(), a.out.c_str());
  }
  nlohmann::json j = result_json(r, paths);
  j["evaluation"] = e.to_json();
  j["per_cell_ml"] = ml.to_json();
  j["compare_png"] = compare;
  j["scene"] = a.scene;
  j["seed"] = a.seed;
  session.finish(j);
}

}  // namespace

void register_classify_commands(CommandGroups& groups) {
  static CommonOptions classify_opts;
  static ClassifyArgs ca;
  CLI::App* c = groups.app->add_subcommand(
      "classify", "classify a scan into road/rough/obstacle/unknown cells (MRF, Gibbs sweeps)");
  c->add_option("SCAN", ca.scans,
                "point clouds (KITTI .bin, .pcd or .npy), directories of them, SemanticKITTI "
                "sequence folders (velodyne/*.bin) or ROS bags (with --topic); one file writes "
                "into DIR, several (or a bag) into DIR/<stem>/ through one classifier")
      ->required()
      ->expected(1, -1);
  add_classify_flags(c, ca.values);
  c->add_option("--out", ca.out, "output directory")->required();
  c->add_option("--topic", ca.topic,
                "a ROS bag input (BAG.bag): its sensor_msgs/PointCloud2 topic; each cloud writes "
                "DIR/<index>/ (000000, ...)");
  add_sensor_flags(c, ca.sensor);
  c->add_flag("--point-labels", ca.point_labels,
              "also write point_labels.npy: uint8 per input point, in input order (0 road, 1 "
              "rough, 2 obstacle, 3 overhead, 4 outside the grid, 255 invalid)");
  c->add_flag("--layers", ca.layers,
              "also write the cell layers ground_height.npy (float32 m, NaN: no ground near), "
              "max_height.npy (float32 m), point_count.npy (int32) and posterior.npy (float32 rows "
              "x cols x 3: how often each cell was road, rough, obstacle over --posterior-sweeps "
              "more sweeps at the final temperature), named in map.yaml (implies --point-labels)");
  c->add_option("--posterior-sweeps", ca.posterior_sweeps,
                "with --layers: the sweeps posterior.npy counts, after the schedule, on a copy of "
                "its labels (the labels are unchanged)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--posterior-temperature", ca.posterior_temperature,
                "with --layers: the posterior sweeps' temperature (1: the MRF's own distribution; "
                "0: the schedule's final temperature)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  c->add_option("--point-picture", ca.point_picture,
                "one scan: also a bird's-eye PNG of its points coloured by point label, with a "
                "legend (implies --point-labels)");
  add_temporal_flags(c, ca.drive);
  c->add_flag("--resume", ca.resume,
              "many scans: skip those whose DIR/<stem>/ outputs are complete (an interrupted run "
              "of the same command: SIGINT or SIGTERM stops it cleanly), classify the rest");
  add_common_options(c, classify_opts);
  c->callback([c] { run_classify(c, classify_opts, ca); });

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
}

}  // namespace vkt::cli
