// SPDX-License-Identifier: Apache-2.0
#include "perf/repro/striper_experiments.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "host/classify/update_rule.h"
#include "host/io/image.h"
#include "host/io/npy.h"
#include "perf/repro/pareto_plot.h"
#include "perf/repro/report_writer.h"

namespace vkt::striper {
namespace {

namespace fs = std::filesystem;
constexpr int kTerrains = 4;
const char* const kTerrainNames[kTerrains] = {"asphalt", "grass", "gravel", "sand"};

void say(const EvaluationOptions& o, const std::string& what) {
  if (o.progress) o.progress(what);
}

// conf[detected][tested]: fraction of the tested terrain's images detected as each terrain.
std::vector<std::vector<double>> confusion(std::span<const int32_t> truth,
                                           std::span<const int32_t> predicted) {
  std::vector<std::vector<double>> conf(kTerrains, std::vector<double>(kTerrains, 0.0));
  std::vector<double> total(kTerrains, 0.0);
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] < 0 || truth[i] >= kTerrains || predicted[i] < 0 || predicted[i] >= kTerrains)
      continue;
    conf[predicted[i]][truth[i]] += 1;
    total[truth[i]] += 1;
  }
  for (int d = 0; d < kTerrains; ++d)
    for (int t = 0; t < kTerrains; ++t)
      if (total[t] > 0) conf[d][t] /= total[t];
  return conf;
}

// Per-terrain accuracy (the diagonal) of the terrains present, and their mean.
nlohmann::json accuracy_json(std::span<const int32_t> truth, std::span<const int32_t> predicted) {
  auto conf = confusion(truth, predicted);
  nlohmann::json a = nlohmann::json::object();
  double sum = 0;
  int present = 0;
  for (int t = 0; t < kTerrains; ++t) {
    if (std::find(truth.begin(), truth.end(), t) == truth.end()) continue;
    a[kTerrainNames[t]] = conf[t][t];
    sum += conf[t][t];
    ++present;
  }
  a["average"] = present ? sum / present : 0.0;
  return a;
}

template <class T>
std::vector<T> pick(std::span<const T> v, std::span<const int32_t> idx, size_t width = 1) {
  std::vector<T> out;
  out.reserve(idx.size() * width);
  for (int32_t i : idx)
    out.insert(out.end(), v.begin() + size_t(i) * width, v.begin() + size_t(i + 1) * width);
  return out;
}

ImageFeatures pick_features(const ImageFeatures& f, std::span<const int32_t> idx) {
  ImageFeatures o;
  o.count = idx.size();
  o.profile = pick<float>(f.profile, idx, f.profile.size() / f.count);
  o.spectrum = pick<float>(f.spectrum, idx, f.spectrum.size() / f.count);
  o.texture = pick<float>(f.texture, idx, f.texture.size() / f.count);
  return o;
}

nlohmann::json stats_json(const classify::UpdateRuleStats& s) {
  return {{"n", s.n},
          {"eta", s.eta},
          {"robustness", s.robustness},
          {"sensitivity", s.sensitivity},
          {"max_delay", s.max_delay},
          {"switches", s.switches},
          {"accurate_switches", s.accurate_switches},
          {"transitions", s.transitions},
          {"missed", s.missed}};
}

// Leave-one-out PNN classes of the training set: each sample's own kernel term (exactly 1, at
// distance 0) is taken out of its class sum, so the training set yields realistic errors.
std::vector<int32_t> leave_one_out(const StriperClassifier& c, const ImageFeatures& train,
                                   std::span<const int32_t> labels) {
  auto x = c.vectors(train);
  auto sums = classify::kernel_distance_cpu(
      x, c.pnn.refs, classify::pnn_scale(c.pnn.groups, c.pnn.sigma), classify::KernelMode::LogSum);
  const size_t B = c.pnn.classes();
  for (size_t q = 0; q < labels.size(); ++q) {
    size_t own = size_t(std::find(c.pnn.labels.begin(), c.pnn.labels.end(), labels[q]) -
                        c.pnn.labels.begin());
    double& ls = sums[q * B + own];  // log(sum) -> log(sum - 1)
    ls = ls > 1e-12 ? ls + std::log1p(-std::exp(-ls)) : -std::numeric_limits<double>::infinity();
  }
  return classify::pnn_from_log_sums(c.pnn, sums).labels;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

// ---- data set ----------------------------------------------------------------------------

StriperDataset::StriperDataset(const std::string& dir) : dir_(dir) {
  std::string path = (fs::path(dir) / "manifest.json").string();
  if (!fs::exists(path))
    throw std::runtime_error(path +
                             ": not found (write a data set with `vkterrain simulate striper`)");
  std::ifstream in(path);
  try {
    in >> manifest_;
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": not valid JSON");
  }
  if (!manifest_.is_object() || manifest_.value("format", "") != "vkterrain-striper/1")
    throw std::runtime_error(path + ": not a striper manifest (format vkterrain-striper/1)");
  if (!manifest_.contains("sets") || !manifest_["sets"].is_object())
    throw std::runtime_error(path + ": no \"sets\"");
  std::string cal = manifest_.value("calibration", "calibration.json");
  calibration_ = read_calibration((fs::path(dir) / cal).string());
}

bool StriperDataset::has_set(const std::string& name) const {
  return manifest_["sets"].contains(name);
}

LabelledSet StriperDataset::load(const std::string& name, FeatureExtractor& extractor,
                                 Profiler* profiler) const {
  const std::string mpath = (fs::path(dir_) / "manifest.json").string();
  if (!has_set(name)) throw std::runtime_error(mpath + ": no set \"" + name + "\"");
  const auto& entry = manifest_["sets"][name];
  LabelledSet s;
  try {
    for (const auto& f : entry.at("images"))
      s.files.push_back((fs::path(dir_) / f.get<std::string>()).string());
    std::vector<size_t> shape;
    s.labels = io::read_npy_as<int32_t>(
        (fs::path(dir_) / entry.at("labels").get<std::string>()).string(), &shape);
  } catch (const nlohmann::json::exception&) {
    throw std::runtime_error(mpath + ": set \"" + name + "\" needs \"images\" and \"labels\"");
  }
  if (s.files.empty()) throw std::runtime_error(mpath + ": set \"" + name + "\" holds no images");
  if (s.labels.size() != s.files.size())
    throw std::runtime_error(mpath + ": set \"" + name + "\" has " +
                             std::to_string(s.files.size()) + " images but " +
                             std::to_string(s.labels.size()) + " labels");
  for (int32_t l : s.labels)
    if (l < 0 || l >= kTerrains)
      throw std::runtime_error(mpath + ": set \"" + name + "\" has a label outside 0..3");
  const int W = calibration_.width, H = calibration_.height, B = extractor.max_batch();
  std::vector<uint8_t> pixels;
  for (size_t first = 0; first < s.files.size(); first += size_t(B)) {
    size_t n = std::min(size_t(B), s.files.size() - first);
    pixels.resize(n * W * H);
    {
      Profiler::CpuScope scope(profiler, "read_png");
      for (size_t i = 0; i < n; ++i) {
        const std::string& file = s.files[first + i];
        io::GrayImage img = io::read_gray_image(file);
        if (img.width != W || img.height != H)
          throw std::runtime_error(file + ": image is " + std::to_string(img.width) + " x " +
                                   std::to_string(img.height) + ", the calibration is for " +
                                   std::to_string(W) + " x " + std::to_string(H));
        std::copy(img.pixels.begin(), img.pixels.end(), pixels.begin() + i * W * H);
      }
    }
    std::vector<std::string> names(s.files.begin() + first, s.files.begin() + first + n);
    s.features.append(extractor.run(pixels, int(n), names, profiler));
  }
  return s;
}

std::vector<int32_t> StriperDataset::sequence(const std::string& name, std::string* set) const {
  const std::string mpath = (fs::path(dir_) / "manifest.json").string();
  if (!manifest_.contains("sequences") || !manifest_["sequences"].contains(name))
    throw std::runtime_error(mpath + ": no sequence \"" + name + "\"");
  const auto& s = manifest_["sequences"][name];
  *set = s.value("set", "");
  auto idx = s.value("indices", std::vector<int32_t>{});
  size_t count = has_set(*set) ? manifest_["sets"][*set].value("count", size_t(0)) : 0;
  for (int32_t i : idx)
    if (i < 0 || size_t(i) >= count)
      throw std::runtime_error(mpath + ": sequence \"" + name + "\" indexes outside its set");
  return idx;
}

// ---- SVG ---------------------------------------------------------------------------------

std::string sequence_svg(std::span<const int32_t> truth, std::span<const int32_t> predicted,
                         std::span<const int32_t> modes, const std::string& title) {
  using experiments::streamed;
  using experiments::svg_element;
  const char* colours[kTerrains] = {"#555555", "#2e8b2e", "#a0784a", "#e6cf80"};
  const double W = 900, bar = 40, left = 130;
  const size_t n = std::max<size_t>(1, truth.size());
  experiments::Svg svg(left + W + 20, 230, 13, false);
  svg.line(svg_element("text", {{"x", "10"}, {"y", "20"}}, title));
  auto row = [&](std::span<const int32_t> v, int r, const char* label) {
    double y = 40 + r * (bar + 15);
    svg.line(svg_element("text", {{"x", "10"}, {"y", streamed(y + bar / 2 + 4)}}, label));
    for (size_t i = 0; i < v.size();) {
      size_t j = i;
      while (j < v.size() && v[j] == v[i]) ++j;
      const char* c = v[i] >= 0 && v[i] < kTerrains ? colours[v[i]] : "#ffffff";
      svg.line(svg_element("rect", {{"x", streamed(left + W * double(i) / n)},
                                    {"y", streamed(y)},
                                    {"width", streamed(W * double(j - i) / n)},
                                    {"height", streamed(bar)},
                                    {"fill", c}}));
      i = j;
    }
  };
  row(truth, 0, "true terrain");
  row(predicted, 1, "classifier");
  row(modes, 2, "update rule");
  for (int t = 0; t < kTerrains; ++t)
    svg.line(svg_element("rect", {{"x", streamed(left + 150 * t)},
                                  {"y", "208"},
                                  {"width", "14"},
                                  {"height", "14"},
                                  {"fill", colours[t]}}) +
             svg_element("text", {{"x", streamed(left + 150 * t + 20)}, {"y", "220"}},
                         kTerrainNames[t]));
  return svg.str();
}

// ---- the experiments ----------------------------------------------------------------------

EvaluationOutput evaluate_striper(Context* ctx, const std::string& dir, const EvaluationOptions& o,
                                  Profiler* profiler) {
  if (o.sets.empty()) throw std::invalid_argument("striper: no feature set to evaluate");
  StriperDataset ds(dir);
  FeatureExtractor extractor(ctx, ds.calibration());
  EvaluationOutput out;
  nlohmann::json& r = out.result;
  r["data"] = dir;
  r["seed"] = ds.manifest().value("seed", 0);

  say(o, "features: train");
  LabelledSet train = ds.load("train", extractor, profiler);
  say(o, "features: validation");
  LabelledSet valid = ds.load("validation", extractor, profiler);
  say(o, "features: test");
  LabelledSet test = ds.load("test", extractor, profiler);
  r["counts"] = {{"train", train.files.size()},
                 {"validation", valid.files.size()},
                 {"test", test.files.size()}};

  std::string vset, tset;
  auto vseq = ds.sequence("validation_transitions", &vset),
       tseq = ds.sequence("test_transitions", &tset);
  if (vset != "validation" || tset != "test")
    throw std::runtime_error(dir +
                             "/manifest.json: transition sequences must index validation and test");
  auto vtruth = pick<int32_t>(valid.labels, vseq), ttruth = pick<int32_t>(test.labels, tseq);
  std::vector<int32_t> trseq;  // the training set in terrain order
  for (int t = 0; t < kTerrains; ++t)
    for (size_t i = 0; i < train.labels.size(); ++i)
      if (train.labels[i] == t) trseq.push_back(int32_t(i));
  auto trtruth = pick<int32_t>(train.labels, trseq);

  std::optional<LabelledSet> red;
  if (ds.has_set("red_sand")) {
    say(o, "features: red_sand");
    red = ds.load("red_sand", extractor, profiler);
  }

  std::vector<StriperClassifier> models;
  for (FeatureSet set : o.sets) {
    const std::string name = feature_set_name(set);
    say(o, "classifier: " + name);
    StriperClassifier c = fit_classifier(ctx, set, train.features, train.labels, valid.features,
                                         valid.labels, o.pca_dims, profiler);
    auto predicted = c.predict(ctx, test.features, profiler);
    r["accuracy"][name] = accuracy_json(test.labels, predicted);
    r["confusion"][name] = confusion(test.labels, predicted);
    r["sigma"][name] = c.pnn.sigma;
    r["validation_accuracy"][name] = c.sweep.accuracy;
    if (set != FeatureSet::Texture) r["pca_variance_kept"] = c.frequency_variance_kept;

    // Update rule: (n, eta) from the training set's leave-one-out classes followed by the
    // validation set's (each in terrain order), judged on the test sequence.
    auto vpred = pick<int32_t>(c.predict(ctx, valid.features, profiler), vseq);
    auto tr_pred = pick<int32_t>(leave_one_out(c, train.features, train.labels), trseq);
    auto sel_pred = tr_pred, sel_truth = trtruth;
    sel_pred.insert(sel_pred.end(), vpred.begin(), vpred.end());
    sel_truth.insert(sel_truth.end(), vtruth.begin(), vtruth.end());
    auto search = classify::pareto_search(sel_pred, sel_truth);
    const auto& chosen = search.all[search.chosen];
    auto tpred = pick<int32_t>(predicted, tseq);
    auto on_test = classify::evaluate_update_rule(tpred, ttruth, chosen.n, chosen.eta);
    nlohmann::json ur = stats_json(on_test);
    ur["selection"] = stats_json(chosen);  // on the leave-one-out training + validation sequence
    ur["pareto"] = nlohmann::json::array();
    for (size_t i : search.pareto)
      ur["pareto"].push_back({{"n", search.all[i].n},
                              {"eta", search.all[i].eta},
                              {"robustness", search.all[i].robustness},
                              {"sensitivity", search.all[i].sensitivity}});
    size_t wrong = 0;
    for (size_t i = 0; i < tpred.size(); ++i) wrong += tpred[i] != ttruth[i];
    ur["classifier_errors_in_sequence"] = wrong;
    r["update_rules"][name] = ur;
    auto modes = classify::apply_update_rule(tpred, chosen.n, chosen.eta);
    out.files.push_back({"pareto_" + name + ".svg", experiments::pareto_svg(search)});
    out.files.push_back(
        {"sequence_" + name + ".svg",
         sequence_svg(ttruth, tpred, modes,
                      "test transitions, " + name + " features, n = " + std::to_string(chosen.n) +
                          ", eta = " + std::to_string(chosen.eta).substr(0, 5))});
    if (red) {
      auto rp = c.predict(ctx, red->features, profiler);
      nlohmann::json fr = nlohmann::json::object();
      for (int t = 0; t < kTerrains; ++t)
        fr[kTerrainNames[t]] = double(std::count(rp.begin(), rp.end(), t)) / double(rp.size());
      r["red_sand"][name] = fr;
    }
    models.push_back(std::move(c));
  }
  const std::string main_set =
      std::find(o.sets.begin(), o.sets.end(), FeatureSet::Combined) != o.sets.end()
          ? "combined"
          : feature_set_name(o.sets.back());
  {
    const auto& ur = r["update_rules"][main_set];
    r["update_rule"] = {{"features", main_set},
                        {"n", ur["n"]},
                        {"eta", ur["eta"]},
                        {"robustness", ur["robustness"]},
                        {"max_delay", ur["max_delay"]},
                        {"sensitivity", ur["sensitivity"]}};
  }

  // Lighting: indoor sets (grass, gravel, sand).
  if (ds.has_set("indoor_653")) {
    say(o, "features: indoor");
    LabelledSet base = ds.load("indoor_653", extractor, profiler);
    std::vector<int32_t> even, odd;
    for (size_t i = 0; i < base.files.size(); ++i) (i % 2 ? odd : even).push_back(int32_t(i));
    if (!even.empty() && !odd.empty()) {
      auto ftr = pick_features(base.features, even), fva = pick_features(base.features, odd);
      auto ltr = pick<int32_t>(base.labels, even), lva = pick<int32_t>(base.labels, odd);
      std::vector<std::pair<std::string, LabelledSet>> tests;
      for (const char* name : {"indoor_338", "indoor_293", "indoor_0.24"})
        if (ds.has_set(name)) tests.push_back({name, ds.load(name, extractor, profiler)});
      for (FeatureSet set : o.sets) {
        const std::string name = feature_set_name(set);
        auto c = fit_classifier(ctx, set, ftr, ltr, fva, lva, o.pca_dims, profiler);
        r["indoor"][name]["653 (held-out half)"] =
            accuracy_json(lva, c.predict(ctx, fva, profiler));
        for (auto& [tn, ts] : tests)
          r["indoor"][name][tn.substr(7)] =
              accuracy_json(ts.labels, c.predict(ctx, ts.features, profiler));
      }
    }
  }

  // Latency: single images from pixels to class (the striper runs at 15 Hz: 66.7 ms).
  if (o.latency_images > 0) {
    say(o, "latency");
    const StriperClassifier& c = models.back();
    FeatureExtractor single(ctx, ds.calibration(), extractor.config(), 1);
    std::optional<PnnRunner> runner;
    if (ctx) runner.emplace(*ctx, c, 1);
    Profiler passes;
    std::vector<double> ms;
    const int n = std::min<int>(o.latency_images, int(test.files.size()));
    for (int i = 0; i < n + 1; ++i) {  // the first run builds the plans: not timed
      io::GrayImage img = io::read_gray_image(test.files[size_t(i % n)]);
      std::string file = test.files[size_t(i % n)];
      auto t0 = std::chrono::steady_clock::now();
      auto f =
          single.run(img.pixels, 1, std::span<const std::string>(&file, 1), i ? &passes : nullptr);
      if (runner)
        runner->predict(f, i ? &passes : nullptr);
      else
        c.predict(nullptr, f, i ? &passes : nullptr);
      double dt =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      if (i) ms.push_back(dt);
    }
    r["latency"] = {{"features", feature_set_name(c.set)},
                    {"images", n},
                    {"median_ms", median(ms)},
                    {"max_ms", ms.empty() ? 0.0 : *std::max_element(ms.begin(), ms.end())},
                    {"budget_ms", 1000.0 / 15.0},
                    {"passes", passes.passes_json()}};
  }
  return out;
}

// ---- Markdown ----------------------------------------------------------------------------

std::string report_markdown(const nlohmann::json& r) {
  using experiments::MarkdownTable;
  using experiments::streamed;
  auto pct = [](double v) { return experiments::format("%.1f%%", 100.0 * v); };
  const std::vector<std::string> terrains(kTerrainNames, kTerrainNames + kTerrains);
  auto with = [](std::vector<std::string> head, const std::vector<std::string>& tail) {
    head.insert(head.end(), tail.begin(), tail.end());
    return head;
  };
  std::ostringstream s;
  s << "# Striper terrain classification (seed 002)\n\nData: `" << r.value("data", "") << "` (seed "
    << r.value("seed", 0) << "); images: train " << r["counts"]["train"] << ", validation "
    << r["counts"]["validation"] << ", test " << r["counts"]["test"] << ".\n\n";
  for (auto& [name, conf] : r["confusion"].items()) {
    MarkdownTable t(with({"detected \\ tested"}, terrains));
    for (int d = 0; d < kTerrains; ++d) {
      std::vector<std::string> row = {kTerrainNames[d]};
      for (int t = 0; t < kTerrains; ++t) row.push_back(pct(conf[d][t].get<double>()));
      t.row(row);
    }
    s << "## " << name
      << " features (test set)\n\nColumns: tested terrain; rows: detected terrain (002 Tables "
         "1-3).\n\n"
      << t.str() << "\nAverage accuracy " << pct(r["accuracy"][name]["average"])
      << "; sigma = " << r["sigma"][name].dump() << " (validation accuracy "
      << pct(r["validation_accuracy"][name]) << ").\n\n";
  }
  if (r.contains("pca_variance_kept"))
    s << "PCA: the kept components of |Y| hold " << pct(r["pca_variance_kept"])
      << " of its variance (002: > 90 %).\n\n";
  MarkdownTable rules({"features", "n", "eta", "robustness", "mean delay", "max delay",
                       "classifier errors in sequence"});
  for (auto& [name, u] : r["update_rules"].items())
    rules.row({name, u["n"].dump(), experiments::format("%.3f", u["eta"].get<double>()),
               pct(u["robustness"]), streamed(u["sensitivity"].get<double>()),
               u["max_delay"].dump(), u["classifier_errors_in_sequence"].dump()});
  s << "## Update rule (002 Sec. 3.3.5)\n\n(n, eta) chosen on the leave-one-out training + "
       "validation sequences (highest robustness, then "
       "smallest mean delay), judged on the test transition sequence.\n\n"
    << rules.str();
  if (r.contains("red_sand")) {
    MarkdownTable t(with({"features"}, terrains));
    for (auto& [name, f] : r["red_sand"].items())
      t.row({name, pct(f["asphalt"]), pct(f["grass"]), pct(f["gravel"]), pct(f["sand"])});
    s << "\n## Red sand, classifiers trained on white sand only (002 Table 4)\n\n" << t.str();
  }
  if (r.contains("indoor")) {
    MarkdownTable t({"features", "lux", "grass", "gravel", "sand", "average"});
    for (auto& [name, byl] : r["indoor"].items())
      for (auto& [lux, a] : byl.items())
        t.row({name, lux, pct(a.value("grass", 0.0)), pct(a.value("gravel", 0.0)),
               pct(a.value("sand", 0.0)), pct(a["average"])});
    s << "\n## Lighting, indoor patches (002 Fig. 16): trained at 653 lux\n\n" << t.str();
  }
  if (r.contains("latency")) {
    const auto& l = r["latency"];
    MarkdownTable t({"pass", "calls", "mean ms"});
    for (const auto& p : l["passes"])
      t.row(
          {p["name"].get<std::string>(), p["calls"].dump(), streamed(p["mean_ms"].get<double>())});
    s << "\n## Speed: one image to a class (" << l["features"].get<std::string>()
      << " features)\n\nMedian " << l["median_ms"].get<double>() << " ms, max "
      << l["max_ms"].get<double>() << " ms over " << l["images"]
      << " images (budget at 15 Hz: 66.7 ms).\n\n"
      << t.str();
  }
  return s.str();
}

}  // namespace vkt::striper
