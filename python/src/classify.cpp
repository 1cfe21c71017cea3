// SPDX-License-Identifier: Apache-2.0
// vkterrain.classify.Pnn / Svm (the CLI's `vkterrain classifier fit|predict`: normalisation,
// optional PCA per feature group, then seed 002's PNN or libsvm's RBF C-SVC, predicted through
// the kernel-distance pass) and vkterrain.update_rule (seed 002's update rule).
#include <pybind11/stl.h>

#include <set>

#include "host/classify/classifier.h"
#include "host/classify/update_rule.h"
#include "python/src/bindings.h"

namespace vkt::py {
namespace {

class Estimator {
 public:
  Estimator(classify::FitOptions o, const std::string& backend, std::optional<int> device)
      : options_(std::move(o)), backend_(backend), device_(device) {
    choose_backend_name(backend);
  }

  void fit(pb::handle x_obj, pb::handle y_obj) {
    auto x = checked_array<float>(x_obj, "x", 2);
    auto y = checked_array<int32_t>(y_obj, "y", 1);
    if (y.shape(0) != x.shape(0))
      bad_argument("y", std::to_string(y.shape(0)) + " labels for " + std::to_string(x.shape(0)) +
                            " rows of x");
    std::set<int32_t> classes(y.data(), y.data() + y.size());
    if (classes.size() < 2) bad_argument("y", "needs at least two classes");
    uint32_t sum = 0;
    for (uint32_t g : options_.groups) sum += g;
    if (!options_.groups.empty() && sum != uint32_t(x.shape(1)))
      bad_argument("groups", "sum " + std::to_string(sum) + " differs from x's " +
                                 std::to_string(x.shape(1)) + " columns");
    SharedBackend& b = shared_backend(backend_, device_);
    {
      pb::gil_scoped_release release;
      std::lock_guard<std::mutex> hold(b.lock);
      model_ = classify::fit_classifier(b.choice.context.get(), {x.data(), size_t(x.size())},
                                        uint32_t(x.shape(1)), {y.data(), size_t(y.size())},
                                        options_, {}, {});
    }
    dims_ = uint32_t(x.shape(1));
  }

  pb::array_t<int32_t> predict(pb::handle x) {
    auto out = run(x);
    pb::array_t<int32_t> a(pb::ssize_t(out.labels.size()));
    std::copy(out.labels.begin(), out.labels.end(), a.mutable_data());
    return a;
  }

  pb::array_t<float> predict_proba(pb::handle x) {
    auto out = run(x);
    return to_array(out.posteriors, {out.labels.size(), model_->labels.size()});
  }

  std::vector<int32_t> classes() const {
    if (!model_) throw std::runtime_error("not fitted: call fit(x, y) first");
    return model_->labels;
  }
  pb::object report() const {
    if (!model_) return pb::none();
    return pb::module_::import("json").attr("loads")(model_->report.dump());
  }
  void save(const std::string& dir) const {
    if (!model_) throw std::runtime_error("not fitted: call fit(x, y) first");
    classify::save_classifier(*model_, dir);
  }
  void load(const std::string& dir) {
    require_file(dir + "/model.json");
    try {
      model_ = classify::load_classifier(dir);
    } catch (const std::runtime_error& e) {
      throw pb::value_error(e.what());
    }
    dims_ = model_->pre.in_dims;
  }

 private:
  void choose_backend_name(const std::string& b) {
    if (b != "auto" && b != "vulkan" && b != "cpu")
      bad_argument("backend", "'" + b + "' is not one of: auto, vulkan, cpu");
  }
  classify::ClassifierOutput run(pb::handle x_obj) {
    if (!model_) throw std::runtime_error("not fitted: call fit(x, y) first");
    auto x = checked_array<float>(x_obj, "x", 2);
    if (uint32_t(x.shape(1)) != dims_)
      bad_argument("x", std::to_string(x.shape(1)) + " columns, the model was fitted on " +
                            std::to_string(dims_));
    SharedBackend& b = shared_backend(backend_, device_);
    pb::gil_scoped_release release;
    std::lock_guard<std::mutex> hold(b.lock);
    return classify::predict_classifier(b.choice.context.get(), *model_,
                                        {x.data(), size_t(x.size())});
  }

  classify::FitOptions options_;
  std::string backend_;
  std::optional<int> device_;
  std::optional<classify::ClassifierModel> model_;
  uint32_t dims_ = 0;
};

// Two Python classes need two C++ types.
struct Pnn : Estimator {
  using Estimator::Estimator;
};
struct Svm : Estimator {
  using Estimator::Estimator;
};

classify::FitOptions common_options(const std::string& kind, std::vector<uint32_t> groups,
                                    const std::string& normalisation, std::optional<uint32_t> pca,
                                    std::optional<double> pca_variance) {
  classify::FitOptions o;
  o.kind = kind;
  o.groups = std::move(groups);
  try {
    o.normalisation = classify::parse_normalisation(normalisation);
  } catch (const std::exception& e) {
    bad_argument("normalisation", e.what());
  }
  if (pca) o.pca.count = *pca;
  if (pca_variance) {
    if (!(*pca_variance > 0 && *pca_variance <= 1))
      bad_argument("pca_variance", "must be in (0, 1]");
    o.pca.variance_fraction = *pca_variance;
  }
  return o;
}

std::unique_ptr<Pnn> make_pnn(std::optional<std::vector<double>> sigma,
                              std::vector<uint32_t> groups,
                              std::optional<std::vector<double>> priors,
                              const std::string& normalisation, std::optional<uint32_t> pca,
                              std::optional<double> pca_variance, const std::string& backend,
                              std::optional<int> device) {
  auto o = common_options("pnn", std::move(groups), normalisation, pca, pca_variance);
  if (sigma) {
    for (double s : *sigma)
      if (!(s > 0) || !std::isfinite(s)) bad_argument("sigma", "values must be finite and > 0");
    o.sigma = *sigma;
  }
  if (priors) o.priors = *priors;
  return std::make_unique<Pnn>(o, backend, device);
}

std::unique_ptr<Svm> make_svm(double C, double gamma, uint32_t seed, std::vector<uint32_t> groups,
                              const std::string& normalisation, std::optional<uint32_t> pca,
                              std::optional<double> pca_variance, const std::string& backend,
                              std::optional<int> device) {
  if (!(C > 0) || !std::isfinite(C)) bad_argument("C", "must be finite and > 0");
  if (!(gamma >= 0) || !std::isfinite(gamma)) bad_argument("gamma", "must be finite and >= 0");
  auto o = common_options("svm", std::move(groups), normalisation, pca, pca_variance);
  o.svm.C = C;
  o.svm.gamma = gamma;
  o.svm.seed = seed;
  return std::make_unique<Svm>(o, backend, device);
}

pb::array_t<int32_t> update_rule(pb::handle predicted, uint32_t n, double eta) {
  auto p = checked_array<int32_t>(predicted, "predicted", 1);
  if (n < 1) bad_argument("n", "must be >= 1");
  if (!(eta > 0 && eta <= 1)) bad_argument("eta", "must be in (0, 1]");
  auto modes = classify::apply_update_rule({p.data(), size_t(p.size())}, n, eta);
  pb::array_t<int32_t> a(pb::ssize_t(modes.size()));
  std::copy(modes.begin(), modes.end(), a.mutable_data());
  return a;
}

const char* kEstimatorMethods = R"doc(
fit(x, y): x (N, D) float32 features, y (N,) int32 labels (any values, at least two classes);
  returns self.
predict(x): (N,) int32 labels as given at fit.
predict_proba(x): (N, classes) float32 posteriors, columns in the order of .classes.
save(dir) / load(dir): the model directory `vkterrain classifier fit --out` writes and
  `vkterrain classifier predict --model` reads.
)doc";

}  // namespace

void register_classify(pb::module_& root) {
  pb::module_ m = root.def_submodule(
      "classify", "Classifiers of pipelines B and C: Pnn (seed 002) and Svm (RBF C-SVC).");
  auto add = [&]<class T>(const char* name, const std::string& doc, T*) {
    return pb::class_<T>(m, name, doc.c_str())
        .def(
            "fit",
            [](pb::object self, pb::handle x, pb::handle y) {
              self.cast<T&>().fit(x, y);
              return self;
            },
            pb::arg("x"), pb::arg("y"), "Fits on x (N, D) float32 and y (N,) int32; returns self.")
        .def("predict", &T::predict, pb::arg("x"), "(N,) int32 labels of x (N, D) float32")
        .def("predict_proba", &T::predict_proba, pb::arg("x"),
             "(N, classes) float32 posteriors, columns in the order of .classes")
        .def("save", &T::save, pb::arg("dir"), "writes the model directory")
        .def("load", &T::load, pb::arg("dir"), "reads a model directory")
        .def_property_readonly("classes", &T::classes, "labels, ascending")
        .def_property_readonly("report", &T::report,
                               "the fit report (sigma sweep, explained variance) as a dict");
  };
  add("Pnn",
      std::string("Probabilistic neural network (seed 002 Eq. 10-16), one smoothing "
                  "factor per feature group.\n\n"
                  "Pnn(sigma=None, groups=[], priors=None, normalisation=\"minmax\", "
                  "pca=None, pca_variance=None, backend=\"auto\", device=None)\n"
                  "sigma: one per group or one for all; None: swept on every 5th "
                  "training row. groups: input columns per feature group.\n") +
          kEstimatorMethods,
      static_cast<Pnn*>(nullptr))
      .def(pb::init(&make_pnn), pb::arg("sigma") = pb::none(),
           pb::arg("groups") = std::vector<uint32_t>{}, pb::arg("priors") = pb::none(),
           pb::arg("normalisation") = "minmax", pb::arg("pca") = pb::none(),
           pb::arg("pca_variance") = pb::none(), pb::arg("backend") = "auto",
           pb::arg("device") = pb::none());
  add("Svm",
      std::string("RBF C-SVC trained by libsvm (probabilities by Platt's sigmoids), "
                  "predicted on the GPU.\n\n"
                  "Svm(C=1.0, gamma=0.0 (libsvm's 1/dims), seed=1, groups=[], "
                  "normalisation=\"minmax\", pca=None, pca_variance=None, "
                  "backend=\"auto\", device=None)\n") +
          kEstimatorMethods,
      static_cast<Svm*>(nullptr))
      .def(pb::init(&make_svm), pb::arg("C") = 1.0, pb::arg("gamma") = 0.0, pb::arg("seed") = 1u,
           pb::arg("groups") = std::vector<uint32_t>{}, pb::arg("normalisation") = "minmax",
           pb::arg("pca") = pb::none(), pb::arg("pca_variance") = pb::none(),
           pb::arg("backend") = "auto", pb::arg("device") = pb::none());

  root.def("update_rule", &update_rule, pb::arg("predicted"), pb::arg("n"), pb::arg("eta"),
           "Seed 002's update rule: per-sample terrain classes to control modes.\n\n"
           "predicted: (T,) int32. At sample t >= n-1 the mode becomes the most frequent class\n"
           "of the last n samples when it fills at least eta * n of them, else the last mode is\n"
           "held; before that there is no mode (-2147483648). Returns (T,) int32 modes\n"
           "(host/classify/update_rule.h).");
}

}  // namespace vkt::py
