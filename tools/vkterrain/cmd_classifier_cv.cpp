// SPDX-License-Identifier: Apache-2.0
// vkterrain classifier cv: stratified k-fold cross-validation of a whole classifier, everything
// fitted inside the training folds (host/classify/cross_validate.h).
//   classifier cv --features F.npy --labels y.npy --model svm|pnn --folds 10 --seed S [--json]
#include <cstdio>

#include "host/classify/cross_validate.h"
#include "host/io/npy.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using namespace vkt::classify;

struct CvArgs {
  std::string features, labels, model = "svm", normalise = "zscore";
  uint32_t folds = 10, seed = 1, pca = 0;
  double pca_var = 0;
  CommonOptions common;
};

nlohmann::json cv_json(const CvResult& r) {
  nlohmann::json folds = nlohmann::json::array();
  for (const CvFold& f : r.fold_detail) {
    nlohmann::json j = {{"train_rows", f.train_rows},
                        {"test_rows", f.test_rows},
                        {"accuracy", f.accuracy},
                        {"dims_after_preprocessing", f.pre.out_dims}};
    if (f.C > 0) j["C"] = f.C, j["gamma"] = f.gamma;
    if (!f.sigma.empty()) j["sigma"] = f.sigma;
    folds.push_back(j);
  }
  nlohmann::json per_class = nlohmann::json::object();
  for (size_t c = 0; c < r.labels.size(); ++c)
    per_class[std::to_string(r.labels[c])] = r.per_class_recall[c];
  return {{"accuracy", r.accuracy},   {"per_class", per_class}, {"labels", r.labels},
          {"confusion", r.confusion}, {"folds", r.folds},       {"fold_detail", folds}};
}

void run_cv(const CvArgs& a) {
  Session session(a.common, a.model == "pnn");
  std::vector<size_t> shape, lshape;
  std::vector<float> x = io::read_npy_as<float>(a.features, &shape);
  if (shape.size() != 2 || shape[0] == 0 || shape[1] == 0)
    throw std::runtime_error(a.features + ": expected a non-empty 2-D array (rows x features)");
  std::vector<int32_t> y = io::read_npy_as<int32_t>(a.labels, &lshape);
  if (y.size() != shape[0])
    throw std::runtime_error(a.labels + ": " + std::to_string(y.size()) + " labels for " +
                             std::to_string(shape[0]) + " rows");
  if (a.pca && a.pca_var > 0) throw std::runtime_error("--pca and --pca-var exclude each other");
  CvOptions o;
  o.model = a.model;
  o.folds = a.folds;
  o.seed = a.seed;
  o.normalisation = parse_normalisation(a.normalise);
  o.pca = PcaChoice{a.pca, a.pca_var};
  CvResult r;
  try {
    r = cross_validate(session.context(), x, uint32_t(shape[1]), y, o, session.profiler());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.features + ": " + e.what());
  }
  if (!a.common.json) {
    std::printf("%s, %u-fold stratified CV (seed %u): accuracy %.4f\n", a.model.c_str(), r.folds,
                a.seed, r.accuracy);
    for (size_t c = 0; c < r.labels.size(); ++c) {
      std::printf("  class %d recall %.3f  confusion", r.labels[c], r.per_class_recall[c]);
      for (uint32_t v : r.confusion[c]) std::printf(" %4u", v);
      std::printf("\n");
    }
  }
  nlohmann::json j = cv_json(r);
  j["model"] = a.model;
  j["seed"] = a.seed;
  j["features"] = a.features;
  j["normalisation"] = a.normalise;
  session.finish(j);
}

}  // namespace

void register_classifier_cv_command(CommandGroups& groups) {
  static CvArgs a;
  CLI::App* cls = groups.app->get_subcommand("classifier");
  CLI::App* c = cls->add_subcommand(
      "cv",
      "stratified k-fold cross-validation: normalisation, PCA and (C, gamma) or sigma fitted "
      "inside each training fold only; accuracy, per-class recall, confusion");
  c->add_option("--features", a.features, "N x D float32 .npy")->required();
  c->add_option("--labels", a.labels, "N int32 .npy")->required();
  c->add_option("--model", a.model, "svm (RBF, (C, gamma) by an inner 5-fold grid search) or pnn")
      ->check(CLI::IsMember({"svm", "pnn"}))
      ->capture_default_str();
  c->add_option("--folds", a.folds, "outer folds")
      ->check(CLI::Range(2u, 1000u))
      ->capture_default_str();
  c->add_option("--seed", a.seed, "fold shuffle and libsvm seed")->capture_default_str();
  c->add_option("--normalise", a.normalise, "zscore, minmax or none (fitted per training fold)")
      ->check(CLI::IsMember({"zscore", "minmax", "none"}))
      ->capture_default_str();
  c->add_option("--pca", a.pca, "keep this many principal components (fitted per training fold)");
  c->add_option("--pca-var", a.pca_var,
                "keep the fewest components reaching this variance fraction");
  add_common_options(c, a.common);
  c->callback([] { run_cv(a); });
}

}  // namespace vkt::cli
