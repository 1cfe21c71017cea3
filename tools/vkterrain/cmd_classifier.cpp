// SPDX-License-Identifier: Apache-2.0
// Classifiers of seeds 001 and 002 (issue 7), on .npy features:
//   vkterrain classifier fit --kind pnn|svm --train X.npy --labels y.npy --out MODEL_DIR ...
//   vkterrain classifier predict --model MODEL_DIR --input X.npy --out P.npy [--labels-out y.npy]
//   vkterrain update-rule --predicted p.npy --truth t.npy [--n N --eta E | --pareto] [--plot F.svg]
// Formats: X float32 or float64, N x D; labels int32 (or uint8), length N, any values, returned
// unchanged; P float32 N x classes, columns in ascending label order. host/classify/README.md.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "host/classify/classifier.h"
#include "host/classify/update_rule.h"
#include "host/io/npy.h"
#include "perf/repro/pareto_plot.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using namespace vkt::classify;

// N x D features as float32 (float64 converted).
std::vector<float> read_features(const std::string& path, uint32_t* dims) {
  io::NpyArray a = io::read_npy(path);
  if (a.shape.size() != 2)
    throw std::runtime_error(path + ": expected a 2-D array (rows x features), got " +
                             std::to_string(a.shape.size()) + "-D");
  if (a.shape[0] == 0 || a.shape[1] == 0) throw std::runtime_error(path + ": empty array");
  if (a.shape[1] > kMaxDims)
    throw std::runtime_error(path + ": " + std::to_string(a.shape[1]) + " features, at most " +
                             std::to_string(kMaxDims));
  std::vector<float> x(a.count());
  if (a.dtype == "f4") {
    std::memcpy(x.data(), a.bytes.data(), x.size() * 4);
  } else if (a.dtype == "f8") {
    const double* d = reinterpret_cast<const double*>(a.bytes.data());
    for (size_t i = 0; i < x.size(); ++i) x[i] = float(d[i]);
  } else {
    throw std::runtime_error(path + ": features must be float32 or float64, not " + a.dtype);
  }
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::runtime_error(path + ": non-finite value at row " +
                               std::to_string(i / a.shape[1]) + ", column " +
                               std::to_string(i % a.shape[1]));
  *dims = uint32_t(a.shape[1]);
  return x;
}

std::vector<int32_t> read_labels(const std::string& path, size_t expected = 0) {
  io::NpyArray a = io::read_npy(path);
  if (a.shape.size() != 1 && !(a.shape.size() == 2 && a.shape[1] == 1))
    throw std::runtime_error(path + ": labels must be a 1-D array");
  if (a.count() == 0) throw std::runtime_error(path + ": empty array");
  std::vector<int32_t> y(a.count());
  if (a.dtype == "i4") {
    std::memcpy(y.data(), a.bytes.data(), y.size() * 4);
  } else if (a.dtype == "u1") {
    for (size_t i = 0; i < y.size(); ++i) y[i] = a.bytes[i];
  } else {
    throw std::runtime_error(path + ": labels must be int32 (or uint8), not " + a.dtype);
  }
  if (expected && y.size() != expected)
    throw std::runtime_error(path + ": " + std::to_string(y.size()) + " labels for " +
                             std::to_string(expected) + " rows");
  return y;
}

template <class T>
std::vector<T> parse_list(const std::string& text, const std::string& flag) {
  std::vector<T> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::istringstream is(item);
    T v;
    if (!(is >> v) || !is.eof())
      throw std::runtime_error(flag + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.empty()) throw std::runtime_error(flag + ": empty list");
  return out;
}

// ---- classifier fit ----------------------------------------------------------------------------

struct FitArgs {
  std::string kind = "pnn", train, labels, validation, validation_labels, normalise = "minmax";
  std::string groups, sigma, priors, out;
  uint32_t pca = 0;
  double pca_var = 0, C = 1.0, gamma = 0;
  uint32_t seed = 1;
};

void run_fit(const CommonOptions& o, const FitArgs& a) {
  Session session(o, a.kind == "pnn");
  uint32_t dims = 0, vdims = 0;
  auto x = read_features(a.train, &dims);
  auto y = read_labels(a.labels, x.size() / dims);
  std::vector<float> xv;
  std::vector<int32_t> yv;
  if (a.validation.empty() != a.validation_labels.empty())
    throw std::runtime_error("--validation and --validation-labels go together");
  if (!a.validation.empty()) {
    xv = read_features(a.validation, &vdims);
    if (vdims != dims)
      throw std::runtime_error(a.validation + ": " + std::to_string(vdims) +
                               " features, training has " + std::to_string(dims));
    yv = read_labels(a.validation_labels, xv.size() / vdims);
  }
  FitOptions f;
  f.kind = a.kind;
  f.normalisation = parse_normalisation(a.normalise);
  if (!a.groups.empty()) f.groups = parse_list<uint32_t>(a.groups, "--groups");
  if (!a.sigma.empty()) f.sigma = parse_list<double>(a.sigma, "--sigma");
  if (!a.priors.empty()) f.priors = parse_list<double>(a.priors, "--priors");
  if (a.pca && a.pca_var > 0) throw std::runtime_error("--pca and --pca-var exclude each other");
  f.pca = PcaChoice{a.pca, a.pca_var};
  f.svm = SvmParams{a.C, a.gamma, a.seed};
  if (a.kind == "svm" && (!f.sigma.empty() || !f.priors.empty()))
    throw std::runtime_error(
        "--sigma and --priors are PNN options (the SVM takes --C and --gamma)");
  ClassifierModel model;
  try {
    model = fit_classifier(session.context(), x, dims, y, f, xv, yv, session.profiler());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.train + ": " + e.what());
  }
  save_classifier(model, a.out);
  nlohmann::json result = {
      {"kind", model.kind},      {"model", a.out},
      {"rows", y.size()},        {"features", dims},
      {"classes", model.labels}, {"dims_after_preprocessing", model.pre.out_dims},
      {"report", model.report}};
  if (model.pnn) result["sigma"] = model.pnn->sigma;
  if (model.svm) result["gamma"] = model.svm->gamma();
  if (!o.json) {
    std::printf("%s model: %zu rows, %u features -> %u after preprocessing, %zu classes -> %s\n",
                model.kind.c_str(), y.size(), dims, model.pre.out_dims, model.labels.size(),
                a.out.c_str());
    if (model.pnn) {
      std::printf("sigma per group:");
      for (double s : model.pnn->sigma) std::printf(" %.6g", s);
      std::printf("\n");
    }
    if (model.report.contains("sigma_sweep"))
      std::printf("validation accuracy at that sigma: %.4f\n",
                  model.report["sigma_sweep"]["validation_accuracy"].get<double>());
    if (model.svm)
      std::printf("support vectors: %u, gamma %.6g\n", model.svm->support_vectors(),
                  model.svm->gamma());
  }
  session.finish(result);
}

// ---- classifier predict ------------------------------------------------------------------------

struct PredictArgs {
  std::string model, input, out, labels_out, truth;
};

void run_predict(const CommonOptions& o, const PredictArgs& a) {
  ClassifierModel model = load_classifier(a.model);
  uint32_t dims = 0;
  auto x = read_features(a.input, &dims);
  if (dims != model.pre.in_dims)
    throw std::runtime_error(a.input + ": " + std::to_string(dims) + " features, the model takes " +
                             std::to_string(model.pre.in_dims));
  Session session(o);
  ClassifierOutput out = predict_classifier(session.context(), model, x, session.profiler());
  const size_t n = x.size() / dims, C = model.labels.size();
  io::write_npy<float>(a.out, out.posteriors, {n, C});
  if (!a.labels_out.empty()) io::write_npy<int32_t>(a.labels_out, out.labels, {n});
  nlohmann::json result = {
      {"kind", model.kind}, {"rows", n}, {"classes", model.labels}, {"posteriors", a.out}};
  if (!a.labels_out.empty()) result["labels"] = a.labels_out;
  if (!a.truth.empty()) {
    auto t = read_labels(a.truth, n);
    size_t correct = 0;
    for (size_t i = 0; i < n; ++i) correct += t[i] == out.labels[i];
    result["accuracy"] = double(correct) / double(n);
  }
  if (!o.json) {
    std::printf("%s: %zu rows -> %s (%zu classes)\n", a.input.c_str(), n, a.out.c_str(), C);
    if (result.contains("accuracy"))
      std::printf("accuracy: %.4f\n", result["accuracy"].get<double>());
  }
  session.finish(result);
}

// ---- update-rule -------------------------------------------------------------------------------

struct UpdateArgs {
  std::string predicted, truth, plot;
  uint32_t n = 0;
  double eta = 0;
  bool pareto = false;
};

nlohmann::json stats_json(const UpdateRuleStats& s) {
  return {{"n", s.n},
          {"eta", s.eta},
          {"robustness", s.robustness},
          {"sensitivity", s.sensitivity},
          {"max_delay", s.max_delay},
          {"switches", s.switches},
          {"accurate_switches", s.accurate_switches},
          {"transitions", s.transitions},
          {"missed_transitions", s.missed},
          {"first_mode_at", s.first_mode_at}};
}

void run_update_rule(const CommonOptions& o, const UpdateArgs& a) {
  Session session(o, false);
  auto predicted = read_labels(a.predicted);
  auto truth = read_labels(a.truth, predicted.size());
  bool single = a.n > 0 || a.eta > 0;
  if (single == a.pareto) throw std::runtime_error("give either --n and --eta, or --pareto");
  if (single && (a.n == 0 || a.eta <= 0)) throw std::runtime_error("--n and --eta go together");
  if (single && a.eta > 1) throw std::runtime_error("--eta must lie in (0, 1]");
  if (!a.plot.empty() && !a.pareto) throw std::runtime_error("--plot needs --pareto");
  nlohmann::json result;
  UpdateRuleStats chosen;
  if (single) {
    Profiler::CpuScope s(session.profiler(), "update_rule");
    chosen = evaluate_update_rule(predicted, truth, a.n, a.eta);
    result = stats_json(chosen);
  } else {
    ParetoSearch search;
    {
      Profiler::CpuScope s(session.profiler(), "pareto_search");
      search = pareto_search(predicted, truth);
    }
    chosen = search.all[search.chosen];
    result = stats_json(chosen);
    nlohmann::json front = nlohmann::json::array();
    for (size_t i : search.pareto) {
      const auto& s = search.all[i];
      front.push_back({{"n", s.n},
                       {"eta", s.eta},
                       {"robustness", s.robustness},
                       {"sensitivity", s.sensitivity}});
    }
    result["pareto"] = front;
    result["evaluated"] = search.all.size();
    if (!a.plot.empty()) {
      std::ofstream f(a.plot);
      f << experiments::pareto_svg(search);
      if (!f) throw std::runtime_error(a.plot + ": cannot write");
    }
  }
  if (!o.json) {
    std::printf(
        "n=%u eta=%.3f: robustness %.4f (%u of %u switches accurate), sensitivity %.3f samples "
        "mean delay, max %u\n",
        chosen.n, chosen.eta, chosen.robustness, chosen.accurate_switches, chosen.switches,
        chosen.sensitivity, chosen.max_delay);
    if (a.pareto)
      std::printf("Pareto set: %zu of %zu (n, eta) pairs\n", result["pareto"].size(),
                  result["evaluated"].get<size_t>());
  }
  session.finish(result);
}

}  // namespace

void register_classifier_commands(CommandGroups& groups) {
  static CommonOptions fit_common, predict_common, update_common;
  static FitArgs fit;
  static PredictArgs pred;
  static UpdateArgs upd;

  CLI::App* cls =
      groups.app->add_subcommand("classifier", "PNN and RBF-SVM classifiers on .npy features");
  cls->require_subcommand(1);

  CLI::App* f = cls->add_subcommand(
      "fit", "fit a PNN or SVM (with normalisation and PCA) and save MODEL_DIR");
  f->add_option("--kind", fit.kind, "pnn or svm")
      ->check(CLI::IsMember({"pnn", "svm"}))
      ->capture_default_str();
  f->add_option("--train", fit.train, "training features, N x D float32/float64 .npy")->required();
  f->add_option("--labels", fit.labels, "training labels, N int32 .npy (any values)")->required();
  f->add_option("--groups", fit.groups,
                "feature group sizes, e.g. 10,4 (one sigma / PCA per group)");
  f->add_option("--validation", fit.validation, "validation features for the PNN's sigma sweep");
  f->add_option("--validation-labels", fit.validation_labels, "validation labels");
  f->add_option("--normalise", fit.normalise, "minmax, zscore or none")
      ->check(CLI::IsMember({"minmax", "zscore", "none"}))
      ->capture_default_str();
  f->add_option("--pca", fit.pca, "keep K principal components per group");
  f->add_option("--pca-var", fit.pca_var,
                "keep the fewest components reaching this variance fraction per group")
      ->check(CLI::Range(0.0, 1.0));
  f->add_option("--C", fit.C, "SVM: cost C")->check(CLI::PositiveNumber)->capture_default_str();
  f->add_option("--gamma", fit.gamma, "SVM: RBF gamma (default 1 / features after preprocessing)")
      ->check(CLI::PositiveNumber);
  f->add_option("--seed", fit.seed, "SVM: seed of libsvm's probability cross-validation")
      ->capture_default_str();
  f->add_option("--sigma", fit.sigma,
                "PNN: smoothing factor(s), one or one per group (default: sweep)");
  f->add_option("--priors", fit.priors,
                "PNN: class priors in ascending label order (default: class frequencies)");
  f->add_option("--out", fit.out, "model directory")->required();
  add_common_options(f, fit_common);
  f->callback([] { run_fit(fit_common, fit); });

  CLI::App* p =
      cls->add_subcommand("predict", "posteriors (N x classes float32) and labels from MODEL_DIR");
  p->add_option("--model", pred.model, "model directory from `classifier fit`")->required();
  p->add_option("--input", pred.input, "features, N x D .npy")->required();
  p->add_option("--out", pred.out, "posteriors .npy (float32, N x classes, ascending labels)")
      ->required();
  p->add_option("--labels-out", pred.labels_out, "predicted labels .npy (int32)");
  p->add_option("--truth", pred.truth, "true labels .npy: report accuracy");
  add_common_options(p, predict_common);
  p->callback([] { run_predict(predict_common, pred); });

  CLI::App* u = groups.app->add_subcommand(
      "update-rule",
      "control modes from classifications (002 Sec. 2.5): one rule or the Pareto search");
  u->add_option("--predicted", upd.predicted, "classified terrain per sample, int32 .npy")
      ->required();
  u->add_option("--truth", upd.truth, "true terrain per sample, int32 .npy")->required();
  u->add_option("--n", upd.n, "window width n (>= 1)")->check(CLI::PositiveNumber);
  u->add_option("--eta", upd.eta, "threshold eta in (0, 1]")->check(CLI::PositiveNumber);
  u->add_flag("--pareto", upd.pareto,
              "search n = 1..20, eta = 0.5..1.0 by 0.025; choose perfect robustness, then best "
              "sensitivity");
  u->add_option("--plot", upd.plot, "with --pareto: robustness-sensitivity plane as SVG");
  add_common_options(u, update_common, false);
  u->callback([] { run_update_rule(update_common, upd); });
}

}  // namespace vkt::cli
