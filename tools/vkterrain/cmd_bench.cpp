// SPDX-License-Identifier: Apache-2.0
// The papers' experiments on the command line (perf/repro, vkt_experiments):
//   vkterrain bench table1 [--frames N]          000 Table I and Fig. 4 (Markdown + SVG)
//   vkterrain bench quality [--seeds ...]        recall on simulated scans, models from other seeds
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/grid/class_model.h"
#include "host/mrf/terrain_classifier.h"
#include "perf/repro/quality.h"
#include "perf/repro/table1.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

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

void register_bench_commands(CommandGroups& groups) {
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
      "quality", "recall of the MRF and of per-cell ML on simulated scans");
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
