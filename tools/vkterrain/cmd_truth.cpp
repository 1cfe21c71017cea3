// SPDX-License-Identifier: Apache-2.0
// Terrain truth from per-point labels (host/eval/label_truth.h):
//   vkterrain truth --points SCAN --point-labels FILE --out truth.npy [--rule v1|v2]
#include <cmath>
#include <cstdio>

#include "host/eval/label_truth.h"
#include "host/grid/class_model.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/io/point_labels.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

struct TruthArgs {
  std::string points, labels, out;
  float size = 100.0f, cell = 0.5f;
  std::string rule_name = "v2";
  eval::TruthRule rule;
};

// What the height test of the rule says, for the summary line.
std::string height_test_text(const eval::TruthRule& r) {
  char buf[160];
  if (r.version == eval::TruthVersion::V1) {
    std::snprintf(buf, sizeof buf, "obstacle points at z <= %.2f m", r.obstacle_max_z());
  } else {
    std::snprintf(buf, sizeof buf, "obstacle points up to %.2f m above the local ground",
                  r.obstacle_max_height_m);
  }
  return std::string("rule ") + eval::truth_version_name(r.version) + ": " + buf;
}

void run_truth(const CommonOptions& o, TruthArgs a) {
  Session session(o, false);
  a.rule.version = eval::parse_truth_version(a.rule_name);
  grid::GridSpec g{a.size, a.cell};
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--grid-size/--cell: ") + e.what());
  }
  if (!std::isfinite(a.rule.sensor_height_m) || !std::isfinite(a.rule.obstacle_max_height_m))
    throw std::runtime_error("--sensor-height and --obstacle-max-height must be finite");
  io::PointCloud cloud = io::read_point_cloud(a.points);
  std::vector<uint8_t> ids = io::read_point_labels(a.labels, cloud.size());
  std::vector<uint8_t> truth = eval::truth_from_point_labels(cloud, ids, g, a.rule);
  const size_t n = size_t(g.cells_per_side());
  io::write_npy<uint8_t>(a.out, truth, {n, n});
  size_t cells[5] = {0, 0, 0, 0, 0};
  for (uint8_t t : truth) ++cells[t == eval::kIgnored ? 4 : t];
  if (!o.json) {
    std::printf(
        "%s + %s: %zu points -> %zu x %zu truth cells: road %zu, rough %zu, obstacle %zu, unknown "
        "%zu, ignored %zu (%s) -> %s\n",
        a.points.c_str(), a.labels.c_str(), cloud.size(), n, n, cells[0], cells[1], cells[2],
        cells[3], cells[4], height_test_text(a.rule).c_str(), a.out.c_str());
  }
  session.finish({{"points", cloud.size()},
                  {"rows", n},
                  {"cols", n},
                  {"rule", eval::truth_version_name(a.rule.version)},
                  {"obstacle_max_height", a.rule.obstacle_max_height_m},
                  {"obstacle_max_z", a.rule.obstacle_max_z()},
                  {"ignored_value", eval::kIgnored},
                  {"cells",
                   {{"road", cells[0]},
                    {"rough", cells[1]},
                    {"obstacle", cells[2]},
                    {"unknown", cells[3]},
                    {"ignored", cells[4]}}},
                  {"out", a.out}});
}

}  // namespace

void register_truth_commands(CommandGroups& groups) {
  static CommonOptions opts;
  static TruthArgs a;
  CLI::App* t = groups.app->add_subcommand(
      "truth", "terrain truth of the grid from per-point SemanticKITTI labels (truth.npy)");
  t->add_option("--points", a.points, "point cloud: KITTI .bin, .pcd or .npy")->required();
  t->add_option("--point-labels", a.labels,
                "per-point labels: SemanticKITTI .label (raw ids) or .npy (learning ids 0..19)")
      ->required();
  t->add_option("--out", a.out, "truth .npy (uint8 rows x cols; 255 = ignored)")->required();
  t->add_option("--grid-size", a.size, "grid side in metres")->capture_default_str();
  t->add_option("--cell", a.cell, "cell side in metres")->capture_default_str();
  t->add_option("--rule", a.rule_name,
                "v2: obstacle points count up to --obstacle-max-height above the local ground "
                "(median z of the ground points of the 5 x 5 cells around, else 21 x 21, else "
                "-sensor-height); v1: above -sensor-height everywhere")
      ->check(CLI::IsMember({"v1", "v2"}))
      ->capture_default_str();
  t->add_option("--sensor-height", a.rule.sensor_height_m,
                "sensor height above the road (m; v2: where no ground point is near)")
      ->capture_default_str();
  t->add_option("--obstacle-max-height", a.rule.obstacle_max_height_m,
                "obstacle points count up to this height above the ground (m)")
      ->capture_default_str();
  t->add_option("--min-obstacle-points", a.rule.min_obstacle_points,
                "obstacle points that make a cell obstacle")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  add_common_options(t, opts, false);
  t->callback([] { run_truth(opts, a); });
}

}  // namespace vkt::cli
