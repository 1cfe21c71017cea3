// SPDX-License-Identifier: Apache-2.0
#include "host/classify/classifier.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "host/io/npy.h"

namespace vkt::classify {

namespace {

std::vector<int32_t> sorted_labels(std::span<const int32_t> y) {
  std::vector<int32_t> l(y.begin(), y.end());
  std::sort(l.begin(), l.end());
  l.erase(std::unique(l.begin(), l.end()), l.end());
  return l;
}

std::vector<double> expand_sigma(std::vector<double> sigma, size_t groups) {
  if (sigma.size() == 1 && groups > 1) sigma.assign(groups, sigma[0]);
  return sigma;
}

void fit_pnn(Context* ctx, ClassifierModel& m, std::span<const float> xt,
             std::span<const int32_t> y, const FitOptions& o, std::span<const float> xv_raw,
             std::span<const int32_t> yv, Profiler* profiler) {
  const uint32_t K = m.pre.out_dims;
  const auto& groups = m.pre.groups_out;
  if (!o.sigma.empty()) {
    m.pnn = pnn_fit(xt, K, y, groups, expand_sigma(o.sigma, groups.size()), o.priors);
    return;
  }
  std::vector<float> xv;
  std::vector<int32_t> yv_used(yv.begin(), yv.end());
  PnnModel sweep_model;
  if (!yv.empty()) {
    xv = m.pre.apply_cpu(xv_raw);
    sweep_model = pnn_fit(xt, K, y, groups, std::vector<double>(groups.size(), 1.0), o.priors);
    m.report["sigma_selection"] = "validation set";
  } else {
    // Hold out every 5th row (deterministic) for the sweep.
    std::vector<float> xs;
    std::vector<int32_t> ys;
    for (size_t i = 0; i < y.size(); ++i) {
      auto row = xt.subspan(i * K, K);
      if (i % 5 == 4) {
        xv.insert(xv.end(), row.begin(), row.end());
        yv_used.push_back(y[i]);
      } else {
        xs.insert(xs.end(), row.begin(), row.end());
        ys.push_back(y[i]);
      }
    }
    if (sorted_labels(ys) != m.labels)
      throw std::invalid_argument(
          "training labels: too few rows per class to hold out a validation set; "
          "give --sigma or --validation");
    sweep_model = pnn_fit(xs, K, ys, groups, std::vector<double>(groups.size(), 1.0), o.priors);
    m.report["sigma_selection"] = "every 5th training row held out";
  }
  auto sweep = pnn_select_sigma(ctx, sweep_model, xv, yv_used, profiler);
  m.report["sigma_sweep"] = {{"sigma", sweep.sigma},
                             {"validation_accuracy", sweep.accuracy},
                             {"mean_log_posterior", sweep.mean_log_posterior},
                             {"evaluations", sweep.evaluations}};
  m.pnn = pnn_fit(xt, K, y, groups, sweep.sigma, o.priors);
}

}  // namespace

ClassifierModel fit_classifier(Context* ctx, std::span<const float> x, uint32_t dims,
                               std::span<const int32_t> y, const FitOptions& o,
                               std::span<const float> xv, std::span<const int32_t> yv,
                               Profiler* profiler) {
  if (o.kind != "pnn" && o.kind != "svm")
    throw std::invalid_argument("kind '" + o.kind + "': expected pnn or svm");
  if (dims == 0 || x.size() != y.size() * dims)
    throw std::invalid_argument("training data: " + std::to_string(y.size()) + " labels for " +
                                std::to_string(dims ? x.size() / dims : 0) + " rows");
  if (!xv.empty() || !yv.empty()) {
    if (xv.size() != yv.size() * dims)
      throw std::invalid_argument("validation data: " + std::to_string(yv.size()) + " labels for " +
                                  std::to_string(xv.size() / dims) + " rows of " +
                                  std::to_string(dims) + " columns");
    check_finite(xv, dims, "validation data");
  }
  ClassifierModel m;
  m.kind = o.kind;
  m.labels = sorted_labels(y);
  if (m.labels.size() < 2)
    throw std::invalid_argument("training labels: need at least two classes");
  for (int32_t l : yv)
    if (!std::binary_search(m.labels.begin(), m.labels.end(), l))
      throw std::invalid_argument("validation labels: " + std::to_string(l) +
                                  " is not a training class");
  m.pre = fit_preprocessor(x, dims, o.groups, o.normalisation, o.pca);
  std::vector<float> xt = m.pre.apply_cpu(x);
  if (m.pre.pca) m.report["explained_variance_ratio"] = m.pre.explained_variance_ratio;
  if (o.kind == "pnn") {
    fit_pnn(ctx, m, xt, y, o, xv, yv, profiler);
  } else {
    Profiler::CpuScope scope(profiler, "svm_train");
    m.svm = svm_fit(xt, m.pre.out_dims, y, o.svm);
    m.report["support_vectors"] = m.svm->support_vectors();
  }
  return m;
}

void save_classifier(const ClassifierModel& m, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create directory (" + ec.message() + ")");
  nlohmann::json j = {{"format", "vkterrain-classifier"},
                      {"version", 1},
                      {"kind", m.kind},
                      {"labels", m.labels},
                      {"preprocessor", m.pre.to_json()},
                      {"report", m.report}};
  if (m.pnn) {
    j["pnn"] = {{"groups", m.pnn->groups},
                {"sigma", m.pnn->sigma},
                {"priors", m.pnn->priors},
                {"block_start", m.pnn->refs.block_start},
                {"train", "pnn_train.npy"}};
    io::write_npy<float>(dir + "/pnn_train.npy", m.pnn->refs.data,
                         {m.pnn->refs.rows(), m.pnn->refs.dims});
  } else {
    j["svm"] = {
        {"model", "svm.model"}, {"gamma", m.svm->gamma()}, {"model_label_order", m.svm->labels()}};
    m.svm->save(dir + "/svm.model");
  }
  std::ofstream out(dir + "/model.json");
  out << j.dump(2) << "\n";
  if (!out) throw std::runtime_error(dir + "/model.json: cannot write");
}

ClassifierModel load_classifier(const std::string& dir) {
  const std::string path = dir + "/model.json";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open (not a model directory?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not valid JSON");
  }
  ClassifierModel m;
  try {
    if (j.value("format", "") != "vkterrain-classifier")
      throw std::runtime_error("not a vkterrain classifier");
    m.kind = j.at("kind").get<std::string>();
    m.labels = j.at("labels").get<std::vector<int32_t>>();
    m.pre = Preprocessor::from_json(j.at("preprocessor"));
    m.report = j.value("report", nlohmann::json::object());
    if (m.kind == "pnn") {
      const auto& p = j.at("pnn");
      std::vector<size_t> shape;
      auto data = io::read_npy_as<float>(dir + "/" + p.at("train").get<std::string>(), &shape);
      if (shape.size() != 2 || shape[1] != m.pre.out_dims)
        throw std::runtime_error("pnn_train.npy does not have the model's " +
                                 std::to_string(m.pre.out_dims) + " columns");
      PnnModel pnn;
      pnn.labels = m.labels;
      pnn.groups = p.at("groups").get<std::vector<uint32_t>>();
      pnn.sigma = p.at("sigma").get<std::vector<double>>();
      pnn.priors = p.at("priors").get<std::vector<double>>();
      pnn.refs.dims = m.pre.out_dims;
      pnn.refs.data = std::move(data);
      pnn.refs.block_start = p.at("block_start").get<std::vector<uint32_t>>();
      pnn.refs.check();
      if (pnn.classes() != pnn.refs.blocks() || pnn.priors.size() != pnn.classes() ||
          pnn.sigma.size() != pnn.groups.size())
        throw std::runtime_error("PNN sizes disagree (classes, priors, groups, sigma)");
      m.pnn = std::move(pnn);
    } else if (m.kind == "svm") {
      m.svm = SvmModel::load(dir + "/" + j.at("svm").at("model").get<std::string>());
      if (m.svm->dims() > m.pre.out_dims)
        throw std::runtime_error("svm.model has more features than the preprocessor gives");
      m.svm->pad_to(m.pre.out_dims);
      auto order = m.svm->labels();
      std::sort(order.begin(), order.end());
      if (order != m.labels) throw std::runtime_error("svm.model labels differ from model.json");
    } else {
      throw std::runtime_error("unknown kind '" + m.kind + "'");
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": missing or malformed field (" + std::string(e.what()) + ")");
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    std::string what = e.what();
    if (what.rfind(dir, 0) == 0) throw;  // already names its file
    throw std::runtime_error(path + ": " + what);
  }
  return m;
}

namespace {

// SVM probabilities come in libsvm's label order; the output columns are ascending labels.
ClassifierOutput svm_output(const ClassifierModel& m, const SvmPrediction& p) {
  const uint32_t C = uint32_t(m.labels.size());
  std::vector<uint32_t> column(C);
  for (uint32_t c = 0; c < C; ++c)
    column[c] = uint32_t(std::lower_bound(m.labels.begin(), m.labels.end(), m.svm->labels()[c]) -
                         m.labels.begin());
  ClassifierOutput out;
  const size_t n = p.probability_labels.size();
  out.posteriors.resize(n * C);
  for (size_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < C; ++c)
      out.posteriors[i * C + column[c]] = float(p.probabilities[i * C + c]);
  out.labels = p.probability_labels;
  return out;
}

// Preprocess + kernel distances in one submission; returns the pass's raw output.
std::vector<double> run_on_gpu(Context& ctx, const ClassifierModel& m, std::span<const float> x,
                               const KernelRefs& refs, std::span<const float> scale,
                               KernelMode mode, Profiler* profiler) {
  const uint32_t n = uint32_t(x.size() / m.pre.in_dims);
  PreprocessPass pre(ctx, m.pre);
  KernelDistancePass pass(ctx, mode, refs);
  KernelRefsGpu gpu_refs(ctx, refs);
  Buffer<float> raw(ctx, x), projected(ctx, size_t(n) * m.pre.out_dims), bscale(ctx, scale);
  Buffer<float> out(ctx, size_t(n) * gpu_refs.blocks * pass.out_width(gpu_refs));
  CommandList list(ctx);
  list.begin();
  list.begin_region("pca_project");
  pre.record(list, raw, n, projected);
  list.end_region();
  list.begin_region(mode == KernelMode::LogSum ? "pnn_kernel_distance" : "svm_kernel_distance");
  pass.record(list, projected, n, gpu_refs, bscale, out);
  list.end_region();
  list.end();
  list.run(profiler);
  auto f = out.download();
  return std::vector<double>(f.begin(), f.end());
}

}  // namespace

ClassifierOutput predict_classifier(Context* ctx, const ClassifierModel& m,
                                    std::span<const float> x, Profiler* profiler) {
  if (x.size() % m.pre.in_dims)
    throw std::invalid_argument("input: not rows x the model's " + std::to_string(m.pre.in_dims) +
                                " columns");
  check_finite(x, m.pre.in_dims, "input");
  if (x.empty()) return {};
  if (!ctx) {
    Profiler::CpuScope scope(profiler, m.kind + "_predict_cpu");
    auto xt = m.pre.apply_cpu(x);
    if (m.pnn) {
      auto p = pnn_predict_cpu(*m.pnn, xt);
      return {p.posteriors, p.labels};
    }
    return svm_output(m, svm_predict_cpu(*m.svm, xt));
  }
  if (m.pnn) {
    auto sums = run_on_gpu(*ctx, m, x, m.pnn->refs, pnn_scale(m.pnn->groups, m.pnn->sigma),
                           KernelMode::LogSum, profiler);
    Profiler::CpuScope scope(profiler, "pnn_posteriors");
    auto p = pnn_from_log_sums(*m.pnn, sums);
    return {p.posteriors, p.labels};
  }
  const KernelRefs& refs = m.svm->refs();
  std::vector<float> scale(refs.dims, float(std::sqrt(m.svm->gamma())));
  auto sums = run_on_gpu(*ctx, m, x, refs, scale, KernelMode::Weighted, profiler);
  Profiler::CpuScope scope(profiler, "svm_coupling");
  SvmPrediction p;
  p.decision = svm_decisions_from_sums(*m.svm, sums);
  svm_finish_prediction(*m.svm, p);
  return svm_output(m, p);
}

}  // namespace vkt::classify
