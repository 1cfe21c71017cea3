// SPDX-License-Identifier: Apache-2.0
// Pipeline A, front half (issue 3):
//   vkterrain convert IN OUT            point clouds between .bin, .pcd and .npy; OUT.bag: a
//                                       scan or a sequence folder as a ROS bag (ros/bag/bag_io.h)
//   vkterrain simulate scan             HDL-64E S2 scan of a procedural scene with truth
//   vkterrain features cells SCAN       binning + cell features -> rows x cols x features .npy
//   vkterrain train --scans DIR...      class model (per class mean/stddev) -> JSON
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "host/eval/label_truth.h"
#include "host/eval/recipe_choice.h"
#include "host/grid/cell_features.h"
#include "host/grid/class_model.h"
#include "host/grid/point_filter.h"
#include "host/grid/train_recipe.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/io/remission.h"
#include "host/sensors/scan_frame.h"
#include "host/sensors/sensor_table.h"
#include "host/sim/scan_sim.h"
#include "host/temporal/drive_poses.h"
#include "ros/bag/bag_io.h"
#include "tools/vkterrain/commands.h"
#include "tools/vkterrain/sensor_flags.h"

namespace vkt::cli {
namespace {

grid::GridSpec checked_grid(float size, float cell,
                            float ground_window = grid::GridSpec{}.ground_window_m) {
  grid::GridSpec g{size, cell, ground_window};
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--grid-size/--cell/--ground-window: ") + e.what());
  }
  return g;
}

io::PointCloud load_cloud(const std::string& path, bool drop_invalid) {
  size_t dropped = 0;
  io::PointCloud cloud = io::read_point_cloud(path, drop_invalid, &dropped);
  if (dropped)
    warn(path + ": dropped " + std::to_string(dropped) + " points with NaN or infinite values");
  io::normalise_remission(cloud);  // the intensity on KITTI's 0..1 scale, as classify reads it
  return cloud;
}

// ---- convert -------------------------------------------------------------------------------

struct ConvertArgs {
  std::string in, out, encoding = "binary";
  bool drop_invalid = false;
  ros::BagWriteOptions bag;  // OUT.bag: --topic, --frame, --rate, --odom-frame
  std::string poses;         // OUT.bag: --poses FILE
};

// A scan job's sequence folder (SEQ/velodyne/NNNNNN.bin -> SEQ), as drive_poses finds it.
std::filesystem::path sequence_of(const io::ScanJob& job) {
  const std::filesystem::path scan(job.path);
  return scan.parent_path().filename() == "velodyne" ? scan.parent_path().parent_path()
                                                     : scan.parent_path();
}

// The poses a bag gets as /tf: --poses FILE, or the sequence folders' poses.txt + calib.txt
// (host/temporal/drive_poses.h: its errors name the file); none where the scans have none.
std::vector<io::Pose> convert_poses(const std::vector<io::ScanJob>& jobs, const std::string& file) {
  const bool posed = std::any_of(jobs.begin(), jobs.end(), [](const io::ScanJob& j) {
    return io::has_sequence_poses(sequence_of(j).string());
  });
  if (file.empty() && !posed) return {};
  return temporal::drive_poses(jobs, file).pose;
}

// IN (a scan, a folder of them or a sequence folder, as classify reads them) -> OUT.bag, one
// PointCloud2 message a scan, in name order.
void run_convert_bag(const CommonOptions& o, const ConvertArgs& a) {
  Session session(o, false);
  std::vector<io::ScanJob> jobs;
  try {
    jobs = io::expand_scans({a.in});
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  std::vector<io::Scan> scans;
  size_t points = 0, dropped = 0;
  for (const auto& j : jobs) {
    scans.push_back(io::read_scan(j.path, a.drop_invalid));
    points += scans.back().points.size();
    dropped += scans.back().no_returns + scans.back().invalid;
  }
  ros::BagWriteOptions bag = a.bag;
  bag.poses = convert_poses(jobs, a.poses);
  ros::write_bag(a.out, scans, bag);
  const std::string tf =
      bag.poses.empty() ? "no poses: no /tf" : "/tf " + bag.odom_frame + " -> " + bag.frame;
  if (!o.json)
    std::printf("%s -> %s: %zu scans on %s (frame %s, %g Hz; %s), %zu points (%zu dropped)\n",
                a.in.c_str(), a.out.c_str(), scans.size(), a.bag.topic.c_str(), a.bag.frame.c_str(),
                a.bag.rate_hz, tf.c_str(), points, dropped);
  session.finish({{"input", a.in},
                  {"output", a.out},
                  {"scans", scans.size()},
                  {"topic", a.bag.topic},
                  {"tf", !bag.poses.empty()},
                  {"points", points},
                  {"dropped", dropped}});
}

// What a conversion keeps: no-returns are dropped (counted), ring, t and reflectivity survive
// into a .pcd only.
std::string lost_fields(const io::Scan& scan, const std::string& out) {
  if (io::cloud_format_for(out) == io::CloudFormat::Pcd) return "";
  std::string lost;
  if (!scan.ring.empty()) lost += " ring";
  if (!scan.t.empty()) lost += " t";
  if (!scan.reflectivity.empty()) lost += " reflectivity";
  return lost;
}

void run_convert(const CommonOptions& o, const ConvertArgs& a) {
  if (ros::is_bag_path(a.out)) return run_convert_bag(o, a);
  Session session(o, false);
  io::cloud_format_for(a.out);  // refuse an unknown output extension before reading
  io::Scan scan;
  {
    Profiler::CpuScope s(session.profiler(), "read");
    scan = io::read_scan(a.in, a.drop_invalid);
  }
  if (scan.invalid)
    warn(a.in + ": dropped " + std::to_string(scan.invalid) +
         " points with NaN or infinite values");
  const std::string lost = lost_fields(scan, a.out);
  if (!lost.empty())
    warn(a.in + ": fields" + lost + " are not kept in " + a.out + " (a .pcd keeps them)");
  {
    Profiler::CpuScope s(session.profiler(), "write");
    io::PcdEncoding e = a.encoding == "ascii"               ? io::PcdEncoding::Ascii
                        : a.encoding == "binary_compressed" ? io::PcdEncoding::BinaryCompressed
                                                            : io::PcdEncoding::Binary;
    io::write_scan(a.out, scan, e);
  }
  if (!o.json) {
    std::printf("%s -> %s: %zu points (%zu no-returns dropped)\n", a.in.c_str(), a.out.c_str(),
                scan.points.size(), scan.no_returns);
  }
  session.finish({{"input", a.in},
                  {"output", a.out},
                  {"points", scan.points.size()},
                  {"dropped", scan.no_returns + scan.invalid},
                  {"fields_lost", lost}});
}

// ---- simulate scan ---------------------------------------------------------------------------

// `simulate scans`: a drive through the scene written as a sequence folder (scan_sim.h).
void run_simulate_drive(const CommonOptions& o, const sim::DriveSimOptions& d,
                        const std::string& out) {
  Session session(o, false);
  int frames = 0;
  try {
    frames = sim::write_simulated_drive(out, d);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("simulate scans: ") + e.what());
  }
  if (!o.json)
    std::printf(
        "%s scene, seed %llu: %d frames at %.1f m/s, %d movers -> %s/{velodyne,labels}/, "
        "poses.txt, calib.txt, sensor_poses.txt\n",
        d.scan.scene.c_str(), (unsigned long long)d.scan.seed, frames, d.speed_mps, d.movers,
        out.c_str());
  session.finish({{"frames", frames}, {"out", out}, {"scene", d.scan.scene}});
}

void run_simulate(const CommonOptions& o, sim::ScanSimOptions s, float size, float cell,
                  const std::string& out) {
  Session session(o, false);
  s.grid = checked_grid(size, cell);
  sim::SimulatedScan scan;
  {
    Profiler::CpuScope p(session.profiler(), "simulate_scan");
    try {
      scan = sim::simulate_scan(s);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(std::string("simulate scan: ") + e.what());
    }
  }
  {
    Profiler::CpuScope p(session.profiler(), "write");
    sim::write_simulated_scan(out, scan);
  }
  size_t classes[4] = {0, 0, 0, 0};
  for (uint8_t t : scan.truth) ++classes[t];
  if (!o.json) {
    std::printf(
        "%s scene, seed %llu: %zu returns of %zu shots, pitch %.2f deg, roll %.2f deg -> "
        "%s/{scan.bin,truth.npy,truth.png}\n",
        s.scene.c_str(), (unsigned long long)s.seed, scan.points.size(), scan.shots, scan.pitch_deg,
        scan.roll_deg, out.c_str());
    std::printf("truth %d x %d: road %zu, rough %zu, obstacle %zu, unknown %zu cells\n", scan.rows,
                scan.cols, classes[0], classes[1], classes[2], classes[3]);
  }
  session.finish({{"scene", s.scene},
                  {"seed", s.seed},
                  {"sensor", s.sensor},
                  {"sensor_height_m", s.sensor_height_m},
                  {"points", scan.points.size()},
                  {"shots", scan.shots},
                  {"pitch_deg", scan.pitch_deg},
                  {"roll_deg", scan.roll_deg},
                  {"rows", scan.rows},
                  {"cols", scan.cols},
                  {"cells",
                   {{"road", classes[0]},
                    {"rough", classes[1]},
                    {"obstacle", classes[2]},
                    {"unknown", classes[3]}}},
                  {"out", out}});
}

// ---- features cells ---------------------------------------------------------------------------

grid::CellFeatures features_on_backend(Session& session, const io::PointCloud& cloud,
                                       const grid::GridSpec& g,
                                       std::span<const float> count_scale = {}) {
  if (Context* ctx = session.context())
    return grid::compute_cell_features_vulkan(*ctx, cloud, g, session.profiler(),
                                              grid::MomentPath::Auto, count_scale);
  Profiler::CpuScope p(session.profiler(), "cell_features_cpu");
  return grid::compute_cell_features_cpu(cloud, g, count_scale);
}

// Every cell feature with its one-line help, from the feature table (`features cells --help`).
std::string cell_feature_help() {
  std::string s = "Features, in the order of the .npy's last axis:\n";
  for (const auto& f : grid::kCellFeatureTable) {
    std::string line = "  " + std::string(f.name);
    line.resize(std::max<size_t>(line.size() + 1, 27), ' ');
    line += f.help;
    if (f.min_count > 1) line += "; needs " + std::to_string(f.min_count) + " points";
    if (f.needs_remission) line += "; needs remission";
    s += line + "\n";
  }
  return s;
}

// The names joined by commas (the `train --features` help).
std::string cell_feature_list() {
  std::string s;
  for (const auto& f : grid::kCellFeatureTable) s += (s.empty() ? "" : ",") + std::string(f.name);
  return s;
}

// The table as JSON (`features cells --list --json`).
nlohmann::json cell_feature_table_json() {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& f : grid::kCellFeatureTable) {
    rows.push_back({{"name", f.name},
                    {"min_count", f.min_count},
                    {"needs_remission", f.needs_remission},
                    {"help", f.help}});
  }
  return rows;
}

struct CellArgs {
  std::string scan, out;
  float size = 100.0f, cell = 0.5f, ground = grid::GridSpec{}.ground_window_m;
  float height_cap = INFINITY;     // GridSpec::height_cap_m
  std::string heights = "sensor";  // sensor: binned as read; ground: levelled as classify does
  bool list = false, drop_invalid = false;
};

void run_cells(const CommonOptions& o, const CellArgs& a) {
  if (a.list) {
    Session session(o, false);
    auto names = grid::cell_feature_names();
    if (!o.json)
      for (const auto& n : names) std::printf("%s\n", n.c_str());
    session.finish({{"features", names}, {"table", cell_feature_table_json()}});
    return;
  }
  if (a.scan.empty())
    throw std::runtime_error("features cells: a SCAN file is required (or --list)");
  if (a.out.empty()) throw std::runtime_error("features cells: --out F.npy is required");
  if (a.out.size() < 4 || a.out.substr(a.out.size() - 4) != ".npy")
    throw std::runtime_error(a.out + ": --out must end in .npy");
  grid::GridSpec g = checked_grid(a.size, a.cell, a.ground);
  g.height_cap_m = a.height_cap;
  Session session(o);
  io::PointCloud cloud;
  {
    Profiler::CpuScope p(session.profiler(), "read");
    cloud = load_cloud(a.scan, a.drop_invalid);
  }
  // count_ratio's scale for the sensor told from the scan (NaN where none matches). With
  // --heights sensor the points are binned as read; with ground they are levelled to the ground
  // plane found in the scan first, as a ground-frame model's classifier does (train, classify).
  sensors::FramedScan framed = sensors::frame_scan(cloud, {}, sensors::SensorSetup{}, g);
  const sensors::ScanFrame& frame = framed.frame;
  if (a.heights == "sensor") framed.points = cloud;
  grid::CellFeatures f = features_on_backend(session, framed.points, g, framed.count_scale);
  io::write_npy<float>(a.out, f.values, {size_t(f.rows), size_t(f.cols), size_t(f.features)});
  size_t occupied = 0;
  for (size_t c = 0; c < f.values.size(); c += size_t(f.features)) occupied += f.values[c] > 0;
  if (!o.json) {
    std::printf(
        "%s: %zu points -> %d x %d cells x %d features (%zu occupied, %zu points outside) -> %s\n",
        a.scan.c_str(), cloud.size(), f.rows, f.cols, f.features, occupied, f.dropped_points,
        a.out.c_str());
  }
  session.finish({{"scan", a.scan},
                  {"points", cloud.size()},
                  {"rows", f.rows},
                  {"cols", f.cols},
                  {"features", grid::cell_feature_names()},
                  {"occupied_cells", occupied},
                  {"dropped_points", f.dropped_points},
                  {"sensor", frame.sensor ? nlohmann::json(frame.sensor->name) : nlohmann::json()},
                  {"heights", a.heights},
                  {"out", a.out}});
}

// ---- train
// ---------------------------------------------------------------------------------------

struct TrainArgs {
  std::vector<std::string> scans;
  std::string out, features;
  float size = 100.0f, cell = 0.5f, ground = grid::GridSpec{}.ground_window_m;
  std::vector<std::string> splits, band_offsets;  // CLASS:FEATURE:EDGES, CLASS:V1,V2,...
  std::vector<float> class_offset;                // road rough obstacle
  bool drivable_prior = false;     // accepted for old scripts: the recipe's prior is on anyway
  bool no_drivable_prior = false;  // leave the road/rough prior out
  bool plain = false;              // 000 Eq. 4 as is: one Gaussian per class, no offsets
  SensorFlags
      sensor;  // --sensor, --sensor-height, --sensor-tilt: the scans' frame (sensor_flags.h)
  std::string heights = "ground";  // ground: levelled to the ground plane; sensor: as read
  std::string max_z;               // "none" or metres; empty: the recipe's
  std::string height_cap;          // "none" or metres; empty: the recipe's
  std::string fit;                 // "robust" or "moments"; empty: the recipe's
  std::string obstacle_lock;       // "none" or an energy margin; empty: the recipe's
  bool no_schedule = false;        // leave the recipe's annealing schedule out of the model
  std::string recipe = "auto";     // auto (leave-one-scan-out choice), level, terrain, relative
};

// Options that shape the recipe: with any of them `--recipe auto` means the built-in models'
// recipe (relative), no choice.
bool shapes_recipe(const TrainArgs& a) {
  return a.plain || !a.features.empty() || !a.splits.empty() || !a.band_offsets.empty() ||
         !a.class_offset.empty() || a.no_drivable_prior || !a.max_z.empty() ||
         !a.height_cap.empty() || !a.fit.empty() || !a.obstacle_lock.empty();
}

grid::TrainRecipe named_recipe(const std::string& name) {
  for (auto& c : grid::candidate_recipes())
    if (c.name == name) return c.recipe;
  throw std::runtime_error("--recipe: unknown recipe '" + name +
                           "' (auto, level, terrain or relative)");
}

std::pair<int, std::vector<float>> parse_band_offsets(const std::string& s) {
  try {
    return grid::parse_band_offsets(s);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--band-offset: ") + e.what());
  }
}

std::string scan_file_in(const std::string& dir) {
  for (const char* name : {"scan.bin", "scan.pcd", "scan.npy"}) {
    if (std::filesystem::exists(dir + "/" + name)) return dir + "/" + name;
  }
  throw std::runtime_error(dir + ": no scan.bin, scan.pcd or scan.npy in this directory");
}

// The base recipe (or the plain one), each part replaced by the options that set it.
grid::TrainRecipe train_recipe(const TrainArgs& a, const std::string& base) {
  grid::TrainRecipe r = a.plain ? grid::plain_recipe() : named_recipe(base);
  if (!a.features.empty()) {
    r.features.clear();
    std::stringstream ss(a.features);
    for (std::string n; std::getline(ss, n, ',');) {
      if (grid::cell_feature_index(n) < 0)
        throw std::runtime_error("--features: unknown feature '" + n +
                                 "' (see `vkterrain features cells --list`)");
      r.features.push_back(n);
    }
  }
  if (!a.splits.empty()) {
    r.splits.clear();
    r.band_offsets = {};  // the recipe's offsets belong to the recipe's bands
    for (const auto& s : a.splits) {
      try {
        r.splits.push_back(grid::parse_component_split(s));
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(std::string("--split: ") + e.what());
      }
    }
  }
  if (!a.band_offsets.empty()) {
    if (r.splits.empty()) throw std::runtime_error("--band-offset needs --split (components)");
    r.band_offsets = {};
    for (const auto& s : a.band_offsets) {
      auto [c, v] = parse_band_offsets(s);
      r.band_offsets[size_t(c)] = v;
    }
  }
  if (!a.class_offset.empty()) {
    if (a.class_offset.size() != 3)
      throw std::runtime_error("--class-offset needs three numbers (road rough obstacle)");
    for (float v : a.class_offset)
      if (!std::isfinite(v)) throw std::runtime_error("--class-offset values must be finite");
    if (a.drivable_prior)
      throw std::runtime_error("--drivable-prior and --class-offset both set the class offsets");
    r.drivable_prior = false;
  }
  if (a.no_drivable_prior) r.drivable_prior = false;
  if (a.max_z == "none") {
    r.max_z = INFINITY;
  } else if (!a.max_z.empty()) {
    char* end = nullptr;
    r.max_z = std::strtof(a.max_z.c_str(), &end);
    if (end == a.max_z.c_str() || *end || !std::isfinite(r.max_z))
      throw std::runtime_error("--max-z: '" + a.max_z + "' is not a number of metres or none");
  }
  if (!a.fit.empty()) r.robust = a.fit == "robust";
  if (a.no_schedule) r.sweeps = {};
  if (a.height_cap == "none") {
    r.height_cap_m = INFINITY;
  } else if (!a.height_cap.empty()) {
    char* end = nullptr;
    r.height_cap_m = std::strtof(a.height_cap.c_str(), &end);
    if (end == a.height_cap.c_str() || *end || !(r.height_cap_m > 0.0f) ||
        !(r.height_cap_m <= 4096.0f))
      throw std::runtime_error("--height-cap: '" + a.height_cap +
                               "' is not a number of metres in (0, 4096] or none");
  }
  if (a.obstacle_lock == "none") {
    r.obstacle_lock = INFINITY;
  } else if (!a.obstacle_lock.empty()) {
    char* end = nullptr;
    r.obstacle_lock = std::strtof(a.obstacle_lock.c_str(), &end);
    if (end == a.obstacle_lock.c_str() || *end || !std::isfinite(r.obstacle_lock))
      throw std::runtime_error("--obstacle-lock: '" + a.obstacle_lock +
                               "' is not a finite energy margin or none");
  }
  return r;
}

struct TrainingScan {
  io::PointCloud cloud;  // every point (each recipe applies its own filter)
  std::vector<uint8_t> truth;
};

TrainingScan load_training_scan(const std::string& dir, const grid::GridSpec& g) {
  TrainingScan t{load_cloud(scan_file_in(dir), false), {}};
  std::vector<size_t> shape;
  t.truth = io::read_npy_as<uint8_t>(dir + "/truth.npy", &shape);
  size_t n = size_t(g.cells_per_side());
  if (shape.size() != 2 || shape[0] != n || shape[1] != n) {
    std::string s;
    for (size_t d : shape) s += (s.empty() ? "" : " x ") + std::to_string(d);
    throw std::runtime_error(dir + "/truth.npy: shape " + s + " does not match the " +
                             std::to_string(n) + " x " + std::to_string(n) +
                             " grid (set --grid-size and --cell as in the simulation)");
  }
  for (uint8_t v : t.truth) {
    if (v > 3 && v != eval::kIgnored)
      throw std::runtime_error(dir + "/truth.npy: class id " + std::to_string(v) +
                               " is not 0..3 or 255 (ignored)");
  }
  return t;
}

// `--recipe auto` without shaping options: leave-one-scan-out over the candidates (CPU).
std::string choose_recipe(const std::vector<TrainingScan>& scans, const grid::GridSpec& g,
                          const sensors::SensorSetup& sensor, bool ground_frame, bool quiet,
                          nlohmann::json& report) {
  std::vector<io::PointCloud> clouds;
  std::vector<std::vector<uint8_t>> truths;
  for (const auto& s : scans) clouds.push_back(s.cloud), truths.push_back(s.truth);
  std::vector<eval::RecipeTrial> trials;
  try {
    trials = eval::try_recipes(grid::candidate_recipes(), clouds, truths, g, sensor, ground_frame);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  const size_t best = eval::best_trial(trials);
  const char* how = scans.size() > 1 ? "leave-one-scan-out" : "in-sample (one scan)";
  if (!quiet) std::printf("recipe choice, %s over %zu scans:\n", how, scans.size());
  report = nlohmann::json::array();
  for (const auto& t : trials) {
    if (!t.skipped.empty()) {
      if (!quiet) std::printf("  %-8s skipped: %s\n", t.recipe.c_str(), t.skipped.c_str());
      report.push_back({{"recipe", t.recipe}, {"skipped", t.skipped}});
      continue;
    }
    if (!quiet)
      std::printf("  %-8s obstacle recall %.3f  drivable recall %.3f%s\n", t.recipe.c_str(),
                  t.held_out.obstacle_recall, t.held_out.drivable_recall,
                  &t == &trials[best] ? "  <- chosen" : "");
    report.push_back({{"recipe", t.recipe},
                      {"obstacle_recall", t.held_out.obstacle_recall},
                      {"drivable_recall", t.held_out.drivable_recall},
                      {"scored", how}});
  }
  return trials[best].recipe;
}

void run_train(const CommonOptions& o, const TrainArgs& a) {
  grid::GridSpec g = checked_grid(a.size, a.cell, a.ground);
  // Every option is checked before any file is read.
  train_recipe(a, a.recipe == "auto" ? "relative" : a.recipe);
  Session session(o);
  std::vector<TrainingScan> scans;
  for (const auto& dir : a.scans) scans.push_back(load_training_scan(dir, g));
  nlohmann::json trials;
  std::string base = a.recipe;
  const sensors::SensorSetup sensor = a.sensor.setup();
  const bool ground_frame = a.heights == "ground";
  if (base == "auto")
    base = shapes_recipe(a) ? "relative"
                            : choose_recipe(scans, g, sensor, ground_frame, o.json, trials);
  grid::TrainRecipe recipe = train_recipe(a, base);
  recipe.ground_frame = ground_frame;
  std::vector<grid::CellFeatures> feats;
  std::vector<std::vector<uint8_t>> truths;
  grid::GridSpec fg = g;
  fg.height_cap_m = recipe.height_cap_m;  // the features the model will be used with
  nlohmann::json frames = nlohmann::json::array();
  std::vector<sensors::FramedScan> framed;
  double heights = 0;
  for (auto& s : scans) {
    // In the ground frame, as the classifier of the model will see each scan.
    framed.push_back(sensors::frame_scan(s.cloud, {}, sensor, g));
    const sensors::ScanFrame& f = framed.back().frame;
    frames.push_back({{"sensor", f.sensor ? nlohmann::json(f.sensor->name) : nlohmann::json()},
                      {"height_m", f.height_m},
                      {"roll_deg", f.roll_deg},
                      {"pitch_deg", f.pitch_deg},
                      {"fallback", f.fallback}});
    heights += f.height_m;
  }
  // The sensor frame: the recipe's point filter (2 m above the ground) at the scans' mean
  // sensor height found, not an assumed one; a --max-z given is the user's own.
  if (!ground_frame && a.max_z.empty() && std::isfinite(recipe.max_z))
    recipe.max_z -= float(heights / double(scans.size()));
  for (size_t k = 0; k < scans.size(); ++k) {
    if (!ground_frame) framed[k].points = scans[k].cloud;  // heights in the sensor frame, as read
    io::PointCloud kept;
    grid::keep_points_below(framed[k].points, recipe.max_z, kept);
    feats.push_back(features_on_backend(session, kept, fg, framed[k].count_scale));
    truths.push_back(std::move(scans[k].truth));
  }
  grid::ClassModel m;
  try {
    m = grid::train_with_recipe(feats, truths, recipe);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  if (!a.class_offset.empty()) {
    m.version = 2;
    m.class_offset = {a.class_offset[0], a.class_offset[1], a.class_offset[2]};
  }
  if (g.ground_window_m != grid::GridSpec{}.ground_window_m) {  // the window classify must use
    m.version = 2;
    m.ground_window_m = g.ground_window_m;
  }
  m.save(a.out);
  if (!o.json) {
    std::printf("trained on %zu scans (road %zu, rough %zu, obstacle %zu cells) -> %s\n",
                a.scans.size(), m.training_cells[0], m.training_cells[1], m.training_cells[2],
                a.out.c_str());
    for (size_t k = 0; k < m.features.size(); ++k) {
      std::printf("  %-20s road %.4f +- %.4f   rough %.4f +- %.4f   obstacle %.4f +- %.4f\n",
                  m.features[k].c_str(), m.mean[0][k], m.stddev[0][k], m.mean[1][k], m.stddev[1][k],
                  m.mean[2][k], m.stddev[2][k]);
    }
    if (m.class_offset != std::array<float, 3>{}) {
      std::printf("  class offsets: road %g, rough %g, obstacle %g\n", m.class_offset[0],
                  m.class_offset[1], m.class_offset[2]);
    }
    for (const auto& k : m.components) {
      std::printf("  component %-8s points [%g, %g)", grid::terrain_name(k.cls), k.count_from,
                  k.count_to);
      for (const auto& r : k.splits) std::printf("  %s [%g, %g)", r.feature.c_str(), r.from, r.to);
      std::printf("  weight %.3f  offset %g  cells %zu\n", k.weight, k.offset, k.cells);
    }
  }
  nlohmann::json out = nlohmann::json::parse(m.to_json());
  out["recipe"] = a.plain ? "plain" : base;
  if (!trials.is_null()) out["recipe_trials"] = trials;
  out["scan_frames"] = frames;
  session.finish(out);
}

}  // namespace

void register_grid_commands(CommandGroups& groups) {
  static CommonOptions conv_opts;
  static ConvertArgs conv;
  CLI::App* c = groups.app->add_subcommand("convert",
                                           "convert a point cloud between KITTI .bin, PCD and .npy "
                                           "(by extension), or scans to a ROS bag "
                                           "(OUT.bag)");
  c->add_option("IN", conv.in,
                "input point cloud (.bin, .pcd, .npy); for OUT.bag also a folder of them")
      ->required();
  c->add_option("OUT", conv.out, "output point cloud (.bin, .pcd, .npy)")->required();
  c->add_flag("--drop-invalid", conv.drop_invalid,
              "drop points with a NaN/Inf intensity, t or reflectivity (with a counted warning) "
              "instead of failing; no-returns, (0, 0, 0) or NaN x, y, z, are always dropped");
  c->add_option("--pcd-encoding", conv.encoding, "DATA of a .pcd output")
      ->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}))
      ->capture_default_str();
  c->add_option("--topic", conv.bag.topic, "a .bag output: the PointCloud2 topic")
      ->capture_default_str();
  c->add_option("--frame", conv.bag.frame, "a .bag output: the clouds' frame_id")
      ->capture_default_str();
  c->add_option("--rate", conv.bag.rate_hz, "a .bag output: scans per second (their stamps)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--odom-frame", conv.bag.odom_frame,
                "a .bag output from a sequence folder (poses.txt + calib.txt) or with --poses: "
                "each scan's pose as /tf, this frame -> --frame, at the cloud's stamp")
      ->capture_default_str();
  c->add_option("--poses", conv.poses,
                "a .bag output: one row-major 3 x 4 sensor-to-world pose a line, one a scan, "
                "written as /tf (default: a sequence folder's own)");
  add_common_options(c, conv_opts, false);
  c->callback([] { run_convert(conv_opts, conv); });

  static CommonOptions sim_opts;
  static sim::ScanSimOptions so;
  static float sim_size = 100.0f, sim_cell = 0.5f;
  static std::string sim_out;
  CLI::App* s = groups.simulate->add_subcommand(
      "scan",
      "simulate a lidar scan (default: an HDL-64E S2 2 m up) with ground truth (scan.bin, "
      "truth.npy, truth.png)");
  s->add_option("--scene", so.scene, "urban, rural or forest")
      ->check(CLI::IsMember(sim::scene_names()))
      ->capture_default_str();
  s->add_option("--seed", so.seed, "random seed (same seed, same files)")->capture_default_str();
  s->add_option("--grid-size", sim_size, "truth grid side in metres (10 .. 200)")
      ->capture_default_str();
  s->add_option("--cell", sim_cell, "truth cell side in metres (>= 0.1)")->capture_default_str();
  std::vector<std::string> sensor_names;
  for (const auto& t : sensors::sensor_table()) sensor_names.push_back(t.name);
  s->add_option(
       "--sensor", so.sensor,
       "the lidar whose beams are cast (host/sensors/README.md): " + sensors::sensor_names())
      ->check(CLI::IsMember(sensor_names))
      ->capture_default_str();
  s->add_option("--azimuth-steps", so.azimuth_steps,
                "shots per beam and turn (default: the sensor's; HDL-64E S2 2048)");
  s->add_option("--min-range", so.min_range_m, "nearest return (m; default: the sensor's)");
  s->add_option("--max-range", so.max_range_m,
                "farthest return (m, <= 120; default: the sensor's)");
  s->add_option(
      "--range-noise", so.range_noise_m,
      "range noise sigma (m; default: the sensor's, 0.02 where its data sheet says none)");
  s->add_option("--attitude-sigma", so.attitude_sigma_deg, "pitch and roll sigma (degrees)")
      ->capture_default_str();
  s->add_option("--sensor-height,--height", so.sensor_height_m,
                "sensor height above the ground under it (m)")
      ->capture_default_str();
  s->add_option("--obstacle-density", so.obstacle_density, "multiplies the number of objects")
      ->capture_default_str();
  s->add_option("--out", sim_out, "output directory")->required();
  add_common_options(s, sim_opts, false);
  s->callback([] { run_simulate(sim_opts, so, sim_size, sim_cell, sim_out); });

  static CommonOptions drive_opts;
  static sim::DriveSimOptions drive;
  static std::string drive_out;
  CLI::App* ds = groups.simulate->add_subcommand(
      "scans",
      "simulate a drive: consecutive HDL-64E scans along the scene's road with poses and "
      "per-point labels, as a SemanticKITTI sequence folder (classify --temporal reads it)");
  ds->add_option("--scene", drive.scan.scene, "urban, rural or forest")
      ->check(CLI::IsMember({"urban", "rural", "forest"}))
      ->capture_default_str();
  ds->add_option("--frames", drive.frames, "scans, 10 a second")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  ds->add_option("--speed", drive.speed_mps, "m/s")
      ->check(CLI::Range(0.0, 50.0))
      ->capture_default_str();
  ds->add_option("--movers", drive.movers, "cars driving the other way (0 .. 16)")
      ->check(CLI::Range(0, 16))
      ->capture_default_str();
  ds->add_option("--seed", drive.scan.seed, "random seed (same seed, same files)")
      ->capture_default_str();
  ds->add_option("--azimuth-steps", drive.scan.azimuth_steps,
                 "shots per beam and turn (default: the sensor's; HDL-64E S2 2048)");
  ds->add_option("--out", drive_out, "output sequence folder")->required();
  add_common_options(ds, drive_opts, false);
  ds->callback([] { run_simulate_drive(drive_opts, drive, drive_out); });

  static CommonOptions cell_opts;
  static CellArgs cell;
  CLI::App* f = groups.features->add_subcommand(
      "cells", "bin a scan into the grid and compute cell features (.npy rows x cols x features)");
  f->add_option("SCAN", cell.scan, "point cloud (.bin, .pcd, .npy)");
  f->add_option("--out", cell.out, "output .npy (float32, rows x cols x features, count first)");
  f->add_option("--grid-size", cell.size, "grid side in metres (10 .. 200)")->capture_default_str();
  f->add_option("--cell", cell.cell, "cell side in metres (>= 0.1)")->capture_default_str();
  f->add_option(
       "--ground-window", cell.ground,
       "half-width in metres of the height_above_ground window (rounded to cells, <= 24 cells)")
      ->capture_default_str();
  f->add_option("--height-cap", cell.height_cap,
                "leave out of each cell's features the points more than this many metres above "
                "its lowest point (default: none; the built-in real model's: 2)")
      ->check(CLI::Range(1e-3, 4096.0));
  f->add_option("--heights", cell.heights,
                "sensor: the points binned as read; ground: levelled to the ground plane found "
                "in the scan first, as classify does for a ground-frame model (both built-in "
                "models)")
      ->check(CLI::IsMember({"ground", "sensor"}))
      ->capture_default_str();
  f->add_flag("--list", cell.list, "print the feature names in order and exit");
  f->footer(cell_feature_help());
  f->add_flag("--drop-invalid", cell.drop_invalid,
              "drop points with NaN/Inf values (with a counted warning)");
  add_common_options(f, cell_opts);
  f->callback([] { run_cells(cell_opts, cell); });

  static CommonOptions train_opts;
  static TrainArgs train;
  CLI::App* t = groups.app->add_subcommand(
      "train",
      "learn a class model (per class mean/stddev of cell features) from scans with truth");
  t->add_option("--scans", train.scans,
                "directories holding scan.bin (or .pcd/.npy) and truth.npy (simulate scan or "
                "vkterrain truth; 255 = ignored cells)")
      ->required()
      ->expected(1, -1);
  t->add_option("--out", train.out, "output model JSON")->required();
  t->add_option("--features", train.features,
                "comma-separated feature names, of " + cell_feature_list() +
                    " (default: the recipe's; `features cells --help` says what each is)");
  t->add_option("--grid-size", train.size, "grid side in metres, as simulated")
      ->capture_default_str();
  t->add_option("--cell", train.cell, "cell side in metres, as simulated")->capture_default_str();
  t->add_option("--ground-window", train.ground,
                "half-width in metres of the height_above_ground window")
      ->capture_default_str();
  t->add_option("--split", train.splits,
                "components: CLASS:count:E1,E2 (point-count bands) or CLASS:FEATURE:E1,... (a "
                "mixture), repeatable (default: road, rough, obstacle:count:4,30 and "
                "obstacle:height_above_ground:1)");
  t->add_option("--band-offset", train.band_offsets,
                "CLASS:V1,V2,...: energy added to the class's components per point-count band "
                "(default: obstacle:-1.5,0,0)");
  t->add_option("--class-offset", train.class_offset,
                "energy added to Ef per class (road rough obstacle)")
      ->expected(3);
  t->add_flag("--drivable-prior", train.drivable_prior,
              "road and rough class offsets from their training shares (-log), a MAP prior between "
              "the drivable classes (on by default)");
  t->add_flag("--no-drivable-prior", train.no_drivable_prior, "leave the road/rough prior out");
  t->add_flag("--plain", train.plain,
              "000 Eq. 4 as is: one Gaussian per class of the grid's default features, no "
              "components, offsets or prior (options above still apply)");
  t->add_option("--max-z", train.max_z,
                "leave out points above this height over the ground plane found per scan (m) in "
                "training and, through the model, in classification; none: keep every point "
                "(default: the recipe's)");
  t->add_option("--height-cap", train.height_cap,
                "leave out of each cell's features the points more than this many metres above "
                "the cell's lowest point (canopies, roofs), in training and, through the model, "
                "in classification; none: keep every point (default: the recipe's)");
  t->add_flag("--no-schedule", train.no_schedule,
              "leave the recipe's annealing schedule out of the model: classify then runs the "
              "MRF's default (100 sweeps from t0 3), as demo and bench table1 expect of the "
              "simulator's model");
  t->add_option("--fit", train.fit,
                "robust: each Gaussian from the median and median absolute deviation of its cells; "
                "moments: from their mean and deviation (000 Eq. 4; default: the recipe's)")
      ->check(CLI::IsMember({"robust", "moments"}));
  t->add_option("--obstacle-lock", train.obstacle_lock,
                "energy margin: a cell whose obstacle energy is below both drivable energies by "
                "more than this stays obstacle whatever its neighbours; none: off (default: the "
                "recipe's)");
  t->add_option("--recipe", train.recipe,
                "auto: try level, terrain and relative by leave-one-scan-out on these scans and "
                "keep the best (with any option above: relative); relative: heights relative to "
                "the local ground, remission and range (both built-in models'); level: for a "
                "level sensor over streets; terrain: heights relative to the cells around, every "
                "point; host/grid/README.md")
      ->check(CLI::IsMember({"auto", "level", "terrain", "relative"}));
  add_sensor_flags(t, train.sensor);
  t->add_option(
       "--heights", train.heights,
       "ground: each scan levelled to the ground plane found in it (or given: --sensor-"
       "height, --sensor-tilt), heights and --max-z above that plane, as classify then "
       "does with the model; sensor: heights in the sensor frame as read (models before "
       "this option; the recipe's point filter then 2 m above the ground at the scans' mean "
       "sensor height found, a --max-z given in the sensor frame)")
      ->check(CLI::IsMember({"ground", "sensor"}))
      ->capture_default_str();
  add_common_options(t, train_opts);
  t->callback([] { run_train(train_opts, train); });
}

}  // namespace vkt::cli
