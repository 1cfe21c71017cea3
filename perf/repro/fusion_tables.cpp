// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/fusion_tables.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "host/io/image.h"
#include "host/io/npy.h"
#include "perf/repro/report_writer.h"

namespace vkt::fusion {
namespace {

nlohmann::json accuracy_json(const Accuracy& a) {
  nlohmann::json j;
  for (int k = 0; k < kTerrainCount; ++k)
    j[terrain_name(k)] =
        std::isnan(a.per_class[k]) ? nlohmann::json() : nlohmann::json(a.per_class[k]);
  j["average"] = a.average;
  return j;
}

std::string percent(double v) {
  if (std::isnan(v)) return "-";
  char b[16];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * v);
  return b;
}

// "four" for the vote's row of table.md.
std::string count_word(int n) {
  static const char* words[] = {"zero", "one", "two", "three", "four", "five", "six", "seven"};
  return n >= 0 && n < 8 ? words[n] : std::to_string(n);
}

}  // namespace

nlohmann::json fusion_report(const FuseResult& r,
                             const std::vector<eval::ChoiceRuleOutcome>& choice_rules) {
  nlohmann::json acc, sensors;
  double feature_ms = 0, classify_ms = 0;
  for (int s = 0; s < kSensorCount; ++s) {
    const SensorOutcome& o = r.sensor[s];
    acc[sensor_key(s)] = accuracy_json(o.accuracy);
    sensors[sensor_key(s)] = {
        {"rows", o.rows},
        {"train_rows", o.train_rows},
        {"dims_in", o.dims_in},
        {"dims_out", o.dims_out},
        {"C", o.C},
        {"gamma", o.gamma},
        {"cv_score", o.cv_score < 0 ? nlohmann::json() : nlohmann::json(o.cv_score)},
        {"weight", o.weight},
        {"label_weight", o.label_weight},
        {"cv_confusion", o.cv_confusion},
        {"cost", o.cost},
        {"cv_patch_accuracy",
         o.cv_patch_accuracy < 0 ? nlohmann::json() : nlohmann::json(o.cv_patch_accuracy)},
        {"feature_ms", o.feature_ms},
        {"classify_ms", o.classify_ms}};
    feature_ms += o.feature_ms;
    classify_ms += o.classify_ms;
  }
  acc["fused"] = accuracy_json(r.fused);
  acc["vote"] = accuracy_json(r.vote);
  size_t test = 0;
  for (uint8_t m : r.test_mask) test += m;
  nlohmann::json cv = nlohmann::json::object();
  for (const FusionCandidate& c : r.fusion_cv) cv[c.name] = c.cv_accuracy;
  nlohmann::json rules = nlohmann::json::array();  // every rule's pick and its test accuracy
  for (const auto& o : choice_rules)
    rules.push_back({{"rule", o.rule}, {"choice", o.choice}, {"accuracy", o.accuracy}});
  return {{"accuracy", acc},
          {"fusion_choice",
           r.fusion_choice.empty() ? nlohmann::json() : nlohmann::json(r.fusion_choice)},
          {"fusion_cv", cv},
          {"fusion_margin",
           r.fusion_choice.empty() ? nlohmann::json() : nlohmann::json(r.fusion_margin)},
          {"fusion_margin_se",
           r.fusion_choice.empty() ? nlohmann::json() : nlohmann::json(r.fusion_margin_se)},
          {"fusion_uncertain", r.fusion_uncertain},
          {"choice_rules", rules},
          {"warnings", r.warnings},
          {"patches", r.patches},
          {"test_patches", test},
          {"sensors", sensors},
          {"mrf",
           {{"sweeps", r.mrf.sweeps},
            {"changed", r.mrf.changed},
            {"initial_energy", r.mrf.initial_energy},
            {"final_energy", r.mrf.final_energy}}},
          {"feature_ms", feature_ms},
          {"classify_ms", classify_ms},
          {"fusion_ms", r.fusion_ms}};
}

std::string fusion_table_markdown(const FuseResult& r) {
  using experiments::MarkdownTable;
  MarkdownTable t({"", "asphalt", "concrete", "grass", "gravel", "average"},
                  MarkdownTable::Rule::Spaced);
  auto row = [&](const std::string& name, const Accuracy& a) {
    std::vector<std::string> cells = {name};
    for (int k = 0; k < kTerrainCount; ++k) cells.push_back(percent(a.per_class[k]));
    cells.push_back(percent(a.average));
    t.row(cells);
  };
  for (int s = 0; s < kSensorCount; ++s) row(kSensors[s].title, r.sensor[s].accuracy);
  row(std::string("majority vote of the ") + count_word(kSensorCount), r.vote);
  row("MRF-based (fused)", r.fused);
  return t.str();
}

void write_strip_png(const FuseResult& r, const std::string& path, int cell) {
  static const uint8_t colour[5][3] = {
      {70, 70, 70}, {190, 190, 190}, {60, 170, 60}, {150, 110, 60}, {0, 0, 0}};
  const int rows = kSensorCount + 2, row_h = 3 * cell, gap = 2;  // truth, sensors, fused
  io::RgbImage img;
  img.width = int(r.patches) * cell;
  img.height = rows * (row_h + gap) + gap;
  if (img.width == 0) throw std::runtime_error(path + ": no patches to draw");
  img.rgb.assign(size_t(img.width) * img.height * 3, 255);
  auto put = [&](int x, int y, const uint8_t* c) {
    uint8_t* p = &img.rgb[(size_t(y) * img.width + x) * 3];
    p[0] = c[0], p[1] = c[1], p[2] = c[2];
  };
  for (int row = 0; row < rows; ++row) {
    for (size_t j = 0; j < r.patches; ++j) {
      int32_t l = row == 0          ? r.truth[j]
                  : row == rows - 1 ? r.mrf.labels[j]
                                    : r.sensor[row - 1].patches.label[j];
      const uint8_t* c = colour[l < 0 || l > 3 ? 4 : l];
      for (int y = 0; y < row_h; ++y)
        for (int x = 0; x < cell; ++x) put(int(j) * cell + x, gap + row * (row_h + gap) + y, c);
      if (row == 0 &&
          !r.test_mask[j]) {  // training patch: a white tick in the middle of the truth row
        static const uint8_t white[3] = {255, 255, 255};
        put(int(j) * cell + cell / 2, gap + row_h / 2, white);
      }
    }
  }
  io::write_png(path, img);
}

nlohmann::json write_fuse_outputs(const FuseResult& r,
                                  const std::vector<eval::ChoiceRuleOutcome>& rules,
                                  const FuseConfig& config, const std::string& drive,
                                  const std::string& out) {
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw std::runtime_error(out + ": cannot create directory: " + ec.message());
  auto path = [&](const char* name) { return (std::filesystem::path(out) / name).string(); };
  nlohmann::json j = fusion_report(r, rules);
  j["drive"] = drive;
  j["train_fraction"] = config.train_fraction;
  j["train_split"] = config.split == TrainSplit::Run ? "run" : "terrain";
  j["svm_search"] = config.svm_search;
  j["platt"] = config.grouped_platt ? "stretch" : "libsvm";
  j["mrf_minimiser"] = config.exact_mrf ? "exact" : "icm";
  using SW = FuseConfig::SensorWeights;
  const SW sw = config.sensor_weights;
  j["sensor_weights"] = sw == SW::Reliability   ? "reliability"
                        : sw == SW::Probability ? "probability"
                        : sw == SW::ClassRecall ? "class-recall"
                                                : "class-precision";
  j["fusion_rule"] =
      config.choose_by_cv ? nlohmann::json(choice_rule_name(config.choice_rule)) : nlohmann::json();
  j["per_patch_ms"] =
      (j["feature_ms"].get<double>() + j["classify_ms"].get<double>() + r.fusion_ms) /
      double(std::max<size_t>(1, r.patches));
  {
    std::ofstream f(path("table.md"));
    f << "Per-sensor and fused accuracy on the test patches of " << drive << " ("
      << j["test_patches"] << " of " << r.patches << " patches; train fraction "
      << config.train_fraction
      << (r.fusion_choice.empty() ? std::string() : "; fusion weights by CV: " + r.fusion_choice)
      << ")\n\n"
      << fusion_table_markdown(r);
  }
  {
    std::ofstream f(path("fusion.json"));
    f << j.dump(2) << "\n";
  }
  std::vector<int32_t> labels(r.truth);
  for (int s = 0; s < kSensorCount; ++s)
    labels.insert(labels.end(), r.sensor[s].patches.label.begin(), r.sensor[s].patches.label.end());
  labels.insert(labels.end(), r.mrf.labels.begin(), r.mrf.labels.end());
  io::write_npy<int32_t>(path("labels.npy"), labels, {size_t(kSensorCount) + 2, r.patches});
  std::vector<float> confidence;
  for (int s = 0; s < kSensorCount; ++s)
    confidence.insert(confidence.end(), r.sensor[s].patches.confidence.begin(),
                      r.sensor[s].patches.confidence.end());
  io::write_npy<float>(path("confidence.npy"), confidence, {size_t(kSensorCount), r.patches});
  write_strip_png(r, path("strip.png"));
  return j;
}

}  // namespace vkt::fusion
