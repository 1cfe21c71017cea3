// SPDX-License-Identifier: Apache-2.0
// Pipeline C, the laser line striper of seed 002 (issue 9):
//   vkterrain simulate striper --seed S [--samples N] --out DIR
//       640 x 480 infrared laser-line images of asphalt, grass, gravel and sand with the
//       calibration, labels and true line rows (host/striper/README.md has the layout);
//   vkterrain striper --data DIR [--features frequency|texture|combined|all] --out OUT [--json]
//       the experiments of 002 Sec. 3: confusion matrices, update rule, lighting, red sand and
//       the per-image speed, written to OUT/report.md, OUT/result.json and OUT/*.svg.
#include <filesystem>
#include <fstream>
#include <iostream>

#include "host/common/progress.h"
#include "host/sim/striper_sim.h"
#include "perf/repro/striper_experiments.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

namespace fs = std::filesystem;

struct SimulateOptions {
  CommonOptions common;
  uint64_t seed = 1;
  int samples = 100;
  int indoor = -1, red = -1;
  std::string out;
};

struct StriperOptions {
  CommonOptions common;
  std::string data, out, features = "all";
  int latency_images = 20;
};

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot write");
  f << text;
  if (!f) throw std::runtime_error(path + ": write error");
}

void run_simulate(const SimulateOptions& o) {
  Session session(o.common, false);
  sim::StriperDatasetOptions d;
  d.seed = o.seed;
  d.samples = o.samples;
  d.indoor_samples = o.indoor;
  d.red_sand_samples = o.red;
  std::unique_ptr<Progress> progress;
  std::string manifest;
  {
    Profiler::CpuScope s(session.profiler(), "simulate striper");
    manifest = sim::simulate_striper_dataset(o.out, d, [&](size_t done, size_t total) {
      if (!progress) progress = std::make_unique<Progress>("simulate striper", total, "images");
      progress->update(done);
    });
  }
  progress.reset();
  nlohmann::json m;
  std::ifstream(manifest) >> m;
  size_t images = 0;
  for (auto& [name, set] : m["sets"].items()) images += set["count"].get<size_t>();
  nlohmann::json result = {
      {"out", o.out}, {"manifest", manifest}, {"images", images}, {"seed", o.seed}};
  if (!session.json()) std::cout << "wrote " << images << " images and " << manifest << "\n";
  session.finish(result);
}

void run_striper(const StriperOptions& o) {
  striper::EvaluationOptions e;
  if (o.features != "all") e.sets = {striper::parse_feature_set(o.features)};
  e.latency_images = o.latency_images;
  if (!fs::exists(o.data)) throw std::runtime_error(o.data + ": no such data directory");
  Session session(o.common);
  e.progress = [&](const std::string& what) {
    if (Progress::enabled()) std::cerr << "vkterrain striper: " << what << "\n";
  };
  striper::EvaluationOutput out;
  {
    Profiler::CpuScope s(session.profiler(), "striper evaluation");
    out = striper::evaluate_striper(session.context(), o.data, e, session.profiler());
  }
  fs::create_directories(o.out);
  std::string md = striper::report_markdown(out.result);
  write_text((fs::path(o.out) / "report.md").string(), md);
  write_text((fs::path(o.out) / "result.json").string(), out.result.dump(2) + "\n");
  for (auto& [name, text] : out.files) write_text((fs::path(o.out) / name).string(), text);
  if (!session.json()) std::cout << md;
  session.finish(out.result);
}

}  // namespace

void register_striper_commands(CommandGroups& groups) {
  auto sim_opts = std::make_shared<SimulateOptions>();
  CLI::App* sim = groups.simulate->add_subcommand(
      "striper",
      "laser line striper images (seed 002): asphalt, grass, gravel, sand, lighting, red sand");
  sim->add_option("--seed", sim_opts->seed, "random seed (same seed, same images)")
      ->capture_default_str();
  sim->add_option("--samples", sim_opts->samples,
                  "images per terrain in each of train, test and validation (002: 500)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  sim->add_option("--indoor-samples", sim_opts->indoor,
                  "images per terrain and lighting level (default samples/2)")
      ->check(CLI::Range(1, 100000));
  sim->add_option("--red-sand-samples", sim_opts->red, "red-sand images (default samples/2)")
      ->check(CLI::Range(1, 100000));
  sim->add_option("--out", sim_opts->out, "output directory")->required();
  add_common_options(sim, sim_opts->common, false);
  sim->callback([sim_opts] { run_simulate(*sim_opts); });

  auto opts = std::make_shared<StriperOptions>();
  CLI::App* cmd = groups.app->add_subcommand(
      "striper",
      "laser line striper terrain classification (seed 002): tables, update rule, speed");
  cmd->add_option("--data", opts->data, "data set directory (vkterrain simulate striper)")
      ->required();
  cmd->add_option("--features", opts->features, "frequency, texture, combined or all")
      ->check(CLI::IsMember({"frequency", "texture", "combined", "all"}))
      ->capture_default_str();
  cmd->add_option("--out", opts->out, "output directory: report.md, result.json, *.svg")
      ->required();
  cmd->add_option("--latency-images", opts->latency_images,
                  "single images timed from pixels to class")
      ->check(CLI::Range(0, 10000))
      ->capture_default_str();
  add_common_options(cmd, opts->common);
  cmd->callback([opts] { run_striper(*opts); });
}

}  // namespace vkt::cli
