// SPDX-License-Identifier: Apache-2.0
// Label maps against truth (host/eval/evaluate.h) and ground points against per-point labels
// (host/eval/ground_eval.h):
//   vkterrain eval --truth T.npy --labels L.npy      cell confusion, recalls, IoU, isolated
//   obstacles vkterrain eval --labels L.npy --points SCAN --point-labels FILE [--truth T.npy |
//   --rule v1|v2]
//                                                                    + ground precision/recall/F1
//   vkterrain eval --ground-mask M.npy --points SCAN --point-labels FILE [--grid-size G]
//                                                                    another method's ground mask
//   vkterrain eval --predicted-points point_labels.npy --points SCAN --point-labels FILE
//                                        our per-point labels: ground scores + point confusion
#include <array>
#include <cmath>
#include <cstdio>

#include "host/eval/evaluate.h"
#include "host/eval/ground_eval.h"
#include "host/eval/label_truth.h"
#include "host/io/class_picture.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/io/point_labels.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

struct EvalArgs {
  std::string truth, labels, points, point_labels, ground_mask, predicted_points;
  std::string picture;                  // truth | labels PNG
  float cell = 0.5f, grid_size = 0.0f;  // grid_size 0: rows x cell of the labels (else 100 m)
  std::string rule = "v2";              // the truth rule when the truth comes from the points
  bool rule_given = false;
};

std::vector<uint8_t> read_label_grid(const std::string& path, std::vector<size_t>& shape,
                                     bool truth) {
  auto v = io::read_npy_as<uint8_t>(path, &shape);
  if (shape.size() != 2 || shape[0] != shape[1])
    throw std::runtime_error(path + ": expected a square 2-D (rows, cols) array");
  for (uint8_t l : v) {
    if (l > 3 && !(truth && l == eval::kIgnored)) {
      throw std::runtime_error(path + ": class id " + std::to_string(l) + " is not 0..3" +
                               (truth ? " or 255 (ignored)" : ""));
    }
  }
  return v;
}

std::string shape_text(const std::vector<size_t>& s) {
  return std::to_string(s[0]) + " x " + std::to_string(s[1]);
}

grid::GridSpec grid_for(const EvalArgs& a, size_t rows) {
  grid::GridSpec g{a.grid_size > 0 ? a.grid_size : (rows ? float(rows) * a.cell : 100.0f), a.cell};
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--grid-size/--cell: ") + e.what());
  }
  if (rows && size_t(g.cells_per_side()) != rows) {
    throw std::runtime_error("--grid-size " + std::to_string(g.size_m) + " / --cell " +
                             std::to_string(g.cell_m) + " do not give the labels' " +
                             std::to_string(rows) + " rows");
  }
  return g;
}

// Truth and labels side by side with one legend (as the demo's compare.png); ignored truth
// cells (255) are drawn as unknown.
void write_comparison(const std::string& path, std::vector<uint8_t> truth,
                      const std::vector<uint8_t>& labels, int rows, int cols) {
  for (uint8_t& t : truth)
    if (t > 3) t = 3;
  std::array<io::ClassGrid, 2> both{io::ClassGrid{truth, rows, cols, "truth"},
                                    io::ClassGrid{labels, rows, cols, "labels"}};
  io::write_class_picture(path, both);
}

// --predicted-points: our point_labels.npy scored per point (ground and the point confusion).
void run_eval_points(const CommonOptions& co, const EvalArgs& a) {
  Session session(co, false);
  const io::PointCloud cloud = io::read_point_cloud(a.points);
  const std::vector<uint8_t> ids = io::read_point_labels(a.point_labels, cloud.size());
  std::vector<size_t> shape;
  const auto predicted = io::read_npy_as<uint8_t>(a.predicted_points, &shape);
  if (shape.size() != 1 || shape[0] != cloud.size())
    throw std::runtime_error(a.predicted_points + ": expected " + std::to_string(cloud.size()) +
                             " uint8 point labels (the scan's point count), got shape " +
                             (shape.empty()
                                  ? std::string("()")
                                  : std::to_string(shape[0]) + (shape.size() > 1 ? " x ..." : "")));
  std::vector<uint8_t> mask;
  eval::PointConfusion pc;
  try {
    mask = eval::ground_mask_from_point_labels(predicted);
    pc = eval::point_confusion(ids, predicted);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.predicted_points + ": " + e.what());
  }
  const eval::GroundEvaluation ge = eval::evaluate_ground(ids, mask);
  if (!co.json) {
    std::printf("ground points (labelled, inside the grid): precision %.4f, recall %.4f, F1 %.4f\n",
                ge.precision, ge.recall, ge.f1);
    const char* truth[] = {"unlabeled", "road", "rough", "obstacle"};
    std::printf("%-10s %9s %9s %9s %9s %9s %9s\n", "truth", "road", "rough", "obstacle", "overhead",
                "outside", "invalid");
    for (int t = 0; t < eval::PointConfusion::kTruth; ++t) {
      std::printf("%-10s", truth[t]);
      for (int p = 0; p < eval::PointConfusion::kPredicted; ++p)
        std::printf(" %9llu", (unsigned long long)pc.count[t][p]);
      std::printf("\n");
    }
  }
  nlohmann::json j = ge.to_json();
  j["point_confusion"] = pc.to_json();
  session.finish(j);
}

void run_eval(const CommonOptions& co, const EvalArgs& a) {
  const bool points = !a.points.empty() || !a.point_labels.empty();
  if (points && (a.points.empty() || a.point_labels.empty()))
    throw std::runtime_error("--points and --point-labels go together");
  const int given = int(!a.labels.empty()) + int(!a.ground_mask.empty());
  if (!a.predicted_points.empty()) {
    if (given)
      throw std::runtime_error("--predicted-points goes without --labels and --ground-mask");
    if (!points) throw std::runtime_error("--predicted-points needs --points and --point-labels");
    run_eval_points(co, a);
    return;
  }
  if (given != 1)
    throw std::runtime_error("give one of --labels (a label grid) and --ground-mask (per point)");
  Session session(co, false);
  if (!a.ground_mask.empty() && !points)
    throw std::runtime_error("--ground-mask needs --points and --point-labels");
  if (!a.picture.empty() && a.labels.empty())
    throw std::runtime_error("--picture draws --labels beside the truth: --labels is required");
  if (a.truth.empty() && !points)
    throw std::runtime_error("--truth (or --points with --point-labels) is required");
  if (a.rule_given && !a.truth.empty())
    throw std::runtime_error("--rule makes the truth from --point-labels: not with --truth");
  eval::TruthRule rule;
  rule.version = eval::parse_truth_version(a.rule);
  nlohmann::json j = nlohmann::json::object();
  std::vector<size_t> ls{0, 0};
  std::vector<uint8_t> labels;
  if (!a.labels.empty()) labels = read_label_grid(a.labels, ls, false);
  grid::GridSpec g = grid_for(a, ls[0]);
  io::PointCloud cloud;
  std::vector<uint8_t> ids;
  if (points) {
    cloud = io::read_point_cloud(a.points);
    ids = io::read_point_labels(a.point_labels, cloud.size());
  }
  if (!labels.empty()) {
    std::vector<size_t> ts;
    std::vector<uint8_t> truth;
    if (!a.truth.empty()) {
      truth = read_label_grid(a.truth, ts, true);
      if (ts != ls) {
        throw std::runtime_error(a.labels + ": shape " + shape_text(ls) + " differs from the " +
                                 "truth's " + shape_text(ts));
      }
    } else {
      truth = eval::truth_from_point_labels(cloud, ids, g, rule);
    }
    if (!a.picture.empty()) write_comparison(a.picture, truth, labels, int(ls[0]), int(ls[1]));
    eval::Evaluation e = eval::evaluate_labels(truth, labels);
    eval::SegmentationScores seg = eval::segmentation_scores(e, truth, labels, ls[0], ls[1]);
    if (!co.json) {
      if (a.truth.empty())
        std::printf("truth from the point labels, rule %s\n",
                    eval::truth_version_name(rule.version));
      std::printf("%s%s", e.table().c_str(), seg.summary().c_str());
    }
    j = e.to_json();
    j.update(seg.to_json());
    if (a.truth.empty()) j["truth_rule"] = eval::truth_version_name(rule.version);
  }
  if (points) {
    std::vector<uint8_t> in_grid = eval::ground_mask_from_labels(
        cloud,
        labels.empty()
            ? std::vector<uint8_t>(size_t(g.cells_per_side()) * size_t(g.cells_per_side()), 0)
            : labels,
        g);
    std::vector<uint8_t> predicted = in_grid;
    if (!a.ground_mask.empty()) {
      std::vector<size_t> ms;
      predicted = io::read_npy_as<uint8_t>(a.ground_mask, &ms);
      if (ms.size() != 1 || ms[0] != cloud.size()) {
        throw std::runtime_error(a.ground_mask + ": expected " + std::to_string(cloud.size()) +
                                 " uint8 values, one per point");
      }
      for (uint8_t& m : predicted) m = m != 0;
    }
    eval::GroundEvaluation ge = eval::evaluate_ground(ids, predicted, in_grid);
    if (!co.json) {
      std::printf(
          "ground points (inside the %g m grid, labelled): precision %.4f, recall %.4f, F1 %.4f "
          "(%llu labelled points scored, %llu unlabeled and %llu outside left out)\n",
          g.size_m, ge.precision, ge.recall, ge.f1,
          (unsigned long long)(ge.true_positive + ge.false_positive + ge.false_negative +
                               ge.true_negative),
          (unsigned long long)ge.unlabeled, (unsigned long long)ge.outside_grid);
    }
    j.update(ge.to_json());
  }
  session.finish(j);
}

}  // namespace

void register_eval_commands(CommandGroups& groups) {
  static CommonOptions opts;
  static EvalArgs a;
  CLI::App* e = groups.app->add_subcommand(
      "eval",
      "compare a label grid with the truth (confusion, precision, recall, IoU, isolated obstacles "
      "kept) and, with per-point labels, score the ground points");
  e->add_option("--truth", a.truth,
                "truth labels, uint8 .npy (rows, cols; 255 = ignored); default with "
                "--point-labels: the truth from the points' labels (vkterrain truth)");
  e->add_option("--labels", a.labels, "labels to evaluate, uint8 .npy (rows, cols)");
  e->add_option("--picture", a.picture,
                "also write truth | labels side by side as a PNG (ignored truth cells drawn as "
                "unknown)");
  e->add_option("--points", a.points, "the scan the labels came from (.bin, .pcd, .npy)");
  e->add_option("--point-labels", a.point_labels,
                "per-point labels of the scan: SemanticKITTI .label or learning-id .npy");
  e->add_option("--ground-mask", a.ground_mask,
                "instead of --labels: uint8 .npy, 1 per ground point (another method's output), "
                "scored on the points inside the grid");
  e->add_option("--predicted-points", a.predicted_points,
                "instead of --labels: point_labels.npy of `vkterrain classify --point-labels` "
                "(per-point ground scores and a per-class point confusion)");
  e->add_option("--rule", a.rule,
                "truth rule when the truth comes from --point-labels (vkterrain truth --rule)")
      ->check(CLI::IsMember({"v1", "v2"}))
      ->capture_default_str();
  e->add_option("--cell", a.cell, "cell side in metres")->capture_default_str();
  e->add_option("--grid-size", a.grid_size,
                "grid side in metres (default: the labels' rows x --cell, else 100)");
  add_common_options(e, opts, false);
  e->callback([e] {
    a.rule_given = e->count("--rule") > 0;
    run_eval(opts, a);
  });
}

}  // namespace vkt::cli
