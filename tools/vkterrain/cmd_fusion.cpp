// SPDX-License-Identifier: Apache-2.0
// Pipeline B (seed 001): `vkterrain simulate drive` writes a simulated multi-sensor drive;
// `vkterrain fuse` runs the per-sensor classifiers and the fusion on one (host/fusion/).
#include <chrono>
#include <cstdio>
#include <map>

#include "host/sim/drive_sim.h"
#include "host/fusion/pipeline.h"
#include "host/eval/fusion_choice.h"
#include "perf/repro/fusion_tables.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

struct SimulateDriveOptions {
  CommonOptions common;
  sim::DriveSimConfig config;
  std::string out;
  bool no_png = false;
  std::vector<std::string> nuisance;  // NAME=VALUE
};

void run_simulate_drive(SimulateDriveOptions& o) {
  for (const std::string& a : o.nuisance) sim::set_nuisance(o.config.nuisance, a);
  Session session(o.common, false);
  fusion::DriveLog log;
  {
    Profiler::CpuScope s(session.profiler(), "simulate");
    log = sim::simulate_drive(o.config);
  }
  {
    Profiler::CpuScope s(session.profiler(), "write");
    fusion::write_drive(log, o.out, !o.no_png);
  }
  double distance = log.truth_s.empty() ? 0.0 : log.truth_s.back();
  if (!o.common.json)
    std::printf(
        "drive: %.1f s, %.0f m, %zu stretches, %zu camera frames, %zu + %zu laser scans -> %s\n",
        log.duration_s, distance, log.stretches.size(), log.camera_t.size(), log.lrf_down_t.size(),
        log.lrf_fwd_t.size(), o.out.c_str());
  session.finish({{"out", o.out},
                  {"seed", o.config.seed},
                  {"duration_s", log.duration_s},
                  {"distance_m", distance},
                  {"stretches", log.stretches.size()},
                  {"camera_frames", log.camera_t.size()},
                  {"lrf_down_scans", log.lrf_down_t.size()},
                  {"lrf_fwd_scans", log.lrf_fwd_t.size()},
                  {"accel_samples", log.accel.size()}});
}

struct FuseOptions {
  CommonOptions common;
  fusion::FuseConfig config;
  std::string drive, out;
};

void run_fuse(const FuseOptions& o) {
  Session session(o.common);
  fusion::DriveLog log;
  {
    Profiler::CpuScope s(session.profiler(), "read_drive");
    log = fusion::read_drive(o.drive);
  }
  fusion::FuseResult r = fusion::run_fusion(log, o.config, session.context(), session.profiler());
  for (const std::string& w : r.warnings) warn(w);
  // Every choice rule's test accuracy beside the configured one's (evaluation, not onboard).
  std::vector<eval::ChoiceRuleOutcome> rules = eval::compare_choice_rules(r, o.config);
  nlohmann::json j = fusion::write_fuse_outputs(r, rules, o.config, o.drive, o.out);
  if (!o.common.json) std::printf("%s", fusion::fusion_table_markdown(r).c_str());
  session.finish(j);
}

}  // namespace

void register_fusion_commands(CommandGroups& groups) {
  auto sim = std::make_shared<SimulateDriveOptions>();
  CLI::App* cmd = groups.simulate->add_subcommand(
      "drive", "simulate a multi-sensor drive over asphalt, concrete, grass and gravel (seed 001)");
  cmd->add_option("--seed", sim->config.seed, "random seed (same seed, same drive)");
  cmd->add_option("--minutes", sim->config.minutes, "drive duration in minutes")
      ->check(CLI::Range(0.05, 120.0));
  cmd->add_option("--out", sim->out, "output directory")->required();
  cmd->add_flag("--no-png", sim->no_png,
                "skip the per-frame camera PNGs (camera.npy is always written)");
  cmd->add_flag(
      "--no-nuisances", [sim](int64_t) { sim->config.nuisance.enabled = false; },
      "sensors without 001's nuisances (texture variation, shadows, engine, defects, roof)");
  cmd->add_option("--nuisance", sim->nuisance,
                  "NAME=VALUE: one nuisance level (host/sim/README.md, 'Nuisances'), repeatable");
  add_common_options(cmd, sim->common, false);
  cmd->callback([sim] { run_simulate_drive(*sim); });

  auto fo = std::make_shared<FuseOptions>();
  CLI::App* fuse = groups.app->add_subcommand(
      "fuse", "classify a drive per sensor (SVM) and fuse the four sensors with 001's chain MRF");
  fuse->add_option("--drive", fo->drive, "drive directory (vkterrain simulate drive)")->required();
  fuse->add_option("--out", fo->out,
                   "output directory: fusion.json, table.md, labels.npy, strip.png")
      ->required();
  fuse->add_option(
          "--train-fraction", fo->config.train_fraction,
          "fraction of each stretch's (--train-split terrain: each terrain's) patches, the first "
          "ones driven, used for training")
      ->check(CLI::Range(0.01, 0.9));
  fuse->add_option("--train-split", fo->config.split,
                   "run: the first patches of every stretch (default); terrain: of each terrain")
      ->transform(choice(std::map<std::string, fusion::TrainSplit>{
          {"run", fusion::TrainSplit::Run}, {"terrain", fusion::TrainSplit::Terrain}}));
  fuse->add_flag(
      "--linear-psd", [fo](int64_t) { fo->config.features.psd_db = false; },
      "accelerometer and scanner PSDs on a linear scale before normalisation (default: dB)");
  fuse->add_option("--accel-n-hi", fo->config.features.accel_n_hi,
                   "accelerometer PSD bins from this spatial frequency (cycles/m) up set to the "
                   "floor (0: none)")
      ->check(CLI::NonNegativeNumber);
  for (int s = 0; s < fusion::kSensorCount; ++s) {
    const fusion::SensorSpec& sensor = fusion::kSensors[s];
    fuse->add_option(std::string("--pca-") + sensor.cli, fo->config.pca[s],
                     std::string("PCA components, ") + sensor.key + " (0: none)");
  }
  fuse->add_flag(
      "--no-svm-search", [fo](int64_t) { fo->config.svm_search = false; },
      "fixed SVM C and gamma (--C, --gamma) instead of the cross-validated grid search");
  fuse->add_option(
          "--platt", fo->config.grouped_platt,
          "folds of the Platt sigmoids' cross-validation: libsvm (random rows, default) or stretch")
      ->transform(choice(std::map<std::string, bool>{{"libsvm", false}, {"stretch", true}}));
  fuse->add_option("--mrf", fo->config.exact_mrf,
                   "minimiser of the chain MRF's energy: icm (001: ICM from x = y, default) or "
                   "exact (Viterbi, for comparison)")
      ->transform(choice(std::map<std::string, bool>{{"icm", false}, {"exact", true}}));
  fuse->add_option(
          "--sensor-weights", fo->config.sensor_weights,
          "chain MRF weights: reliability (patch confidence x the sensor's log-odds weight of its "
          "cross-validated score, default), probability (patch confidence only), "
          "class-recall or class-precision (the log-odds weight per label given, from the CV "
          "confusion)")
      ->transform(choice(std::map<std::string, fusion::FuseConfig::SensorWeights>{
          {"reliability", fusion::FuseConfig::SensorWeights::Reliability},
          {"probability", fusion::FuseConfig::SensorWeights::Probability},
          {"class-recall", fusion::FuseConfig::SensorWeights::ClassRecall},
          {"class-precision", fusion::FuseConfig::SensorWeights::ClassPrecision}}));
  fuse->add_option("--fusion-choice", fo->config.choose_by_cv,
                   "cv: the chain MRF's weights chosen by held-out accuracy on the training "
                   "patches among the configured ones, equal, per-label precision and each sensor "
                   "alone (default); mrf: the configured weights")
      ->transform(choice(std::map<std::string, bool>{{"cv", true}, {"mrf", false}}));
  using Rule = fusion::FuseConfig::ChoiceRule;
  fuse->add_option("--fusion-rule", fo->config.choice_rule,
                   "how --fusion-choice cv picks among the candidates (host/fusion/README.md "
                   "\"Choosing when the held-out estimates are uncertain\"): guarded (default: "
                   "nested cross-validation, but the best sensor alone when a terrain's training "
                   "patches lie in one stretch), nested, nested-se (fusion only when it beats the "
                   "best sensor by more than one standard error) or argmax (the highest held-out "
                   "accuracy, each candidate scored on the labels it was fitted on)")
      ->transform(choice(std::map<std::string, Rule>{{"guarded", Rule::Guarded},
                                                     {"nested", Rule::Nested},
                                                     {"nested-se", Rule::NestedSe},
                                                     {"argmax", Rule::Argmax}}));
  fuse->add_option("--C", fo->config.svm.C, "SVM cost C, with --no-svm-search")
      ->check(CLI::PositiveNumber);
  fuse->add_option("--gamma", fo->config.svm.gamma,
                   "RBF gamma (0: 1 / dimensions), with --no-svm-search")
      ->check(CLI::NonNegativeNumber);
  fuse->add_option("--glcm-levels", fo->config.features.glcm_levels,
                   "camera grey levels for the GLCM")
      ->check(CLI::Range(2, 256));
  add_common_options(fuse, fo->common);
  fuse->callback([fo] { run_fuse(*fo); });
}

}  // namespace vkt::cli
