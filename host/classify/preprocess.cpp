// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   preprocess_pca  normalisation and projection of query rows (PcaProjector)
#include "host/classify/preprocess.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace vkt::classify {

Normalisation parse_normalisation(const std::string& name) {
  if (name == "none") return Normalisation::None;
  if (name == "minmax") return Normalisation::MinMax;
  if (name == "zscore") return Normalisation::ZScore;
  throw std::invalid_argument("normalisation '" + name + "': expected minmax, zscore or none");
}

std::string to_string(Normalisation n) {
  switch (n) {
    case Normalisation::MinMax: return "minmax";
    case Normalisation::ZScore: return "zscore";
    default: return "none";
  }
}

void check_finite(std::span<const float> x, uint32_t dims, const std::string& what) {
  for (size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      throw std::invalid_argument(what + ": non-finite value at row " + std::to_string(i / dims) +
                                  ", column " + std::to_string(i % dims));
}

namespace {

void fit_normaliser(Preprocessor& p, std::span<const float> x, size_t n) {
  const uint32_t D = p.in_dims;
  p.offset.assign(D, 0.0);
  p.scale.assign(D, 1.0);
  if (p.normalisation == Normalisation::None) return;
  for (uint32_t d = 0; d < D; ++d) {
    double lo = x[d], hi = x[d], sum = 0;
    for (size_t i = 0; i < n; ++i) {
      double v = x[i * D + d];
      lo = std::min(lo, v);
      hi = std::max(hi, v);
      sum += v;
    }
    if (p.normalisation == Normalisation::MinMax) {
      p.offset[d] = lo;
      p.scale[d] = hi > lo ? 1.0 / (hi - lo) : 1.0;
    } else {
      double mean = sum / double(n), ss = 0;
      for (size_t i = 0; i < n; ++i) ss += (x[i * D + d] - mean) * (x[i * D + d] - mean);
      double sd = std::sqrt(ss / double(n));
      p.offset[d] = mean;
      p.scale[d] = sd > 0 ? 1.0 / sd : 1.0;
    }
  }
}

// PCA of one group's normalised columns [first, first + size): fills the group's block.
void fit_group_pca(Preprocessor& p, const Eigen::MatrixXd& xn, uint32_t first, uint32_t size,
                   const PcaChoice& choice, std::vector<Eigen::VectorXd>& columns,
                   std::vector<uint32_t>& column_first) {
  const Eigen::Index n = xn.rows();
  Eigen::MatrixXd block = xn.middleCols(first, size);
  Eigen::RowVectorXd mean = block.colwise().mean();
  for (uint32_t d = 0; d < size; ++d) p.mean[first + d] = mean[d];
  Eigen::MatrixXd centred = block.rowwise() - mean;
  Eigen::MatrixXd cov = centred.transpose() * centred / double(std::max<Eigen::Index>(n - 1, 1));
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  Eigen::VectorXd values = eig.eigenvalues().reverse().cwiseMax(0.0);
  Eigen::MatrixXd vectors = eig.eigenvectors().rowwise().reverse();
  double total = values.sum();
  uint32_t k = size;
  if (choice.count > 0) {
    k = std::min(choice.count, size);
  } else if (total > 0) {
    double cumulative = 0;
    for (k = 0; k < size;) {
      cumulative += values[k++];
      if (cumulative / total >= choice.variance_fraction - 1e-12) break;
    }
  }
  for (uint32_t c = 0; c < k; ++c) {
    Eigen::VectorXd v = vectors.col(c);
    Eigen::Index arg;
    v.cwiseAbs().maxCoeff(&arg);
    if (v[arg] < 0) v = -v;
    columns.push_back(v);
    column_first.push_back(first);
    p.explained_variance.push_back(values[c]);
    p.explained_variance_ratio.push_back(total > 0 ? values[c] / total : 0.0);
  }
  p.groups_out.push_back(k);
}

}  // namespace

Preprocessor fit_preprocessor(std::span<const float> x, uint32_t dims, std::vector<uint32_t> groups,
                              Normalisation normalisation, PcaChoice pca) {
  if (dims == 0) throw std::invalid_argument("training data: zero columns");
  if (x.empty()) throw std::invalid_argument("training data: no rows");
  if (x.size() % dims) throw std::invalid_argument("training data: size is not rows x columns");
  check_finite(x, dims, "training data");
  if (groups.empty()) groups = {dims};
  if (std::accumulate(groups.begin(), groups.end(), 0u) != dims ||
      std::count(groups.begin(), groups.end(), 0u))
    throw std::invalid_argument("feature groups: sizes must be positive and sum to " +
                                std::to_string(dims) + " columns");
  if (pca.variance_fraction < 0 || pca.variance_fraction > 1)
    throw std::invalid_argument("PCA variance fraction must lie in (0, 1]");
  const size_t n = x.size() / dims;
  Preprocessor p;
  p.normalisation = normalisation;
  p.in_dims = dims;
  p.groups_in = groups;
  fit_normaliser(p, x, n);
  p.mean.assign(dims, 0.0);
  p.pca = pca.enabled();
  if (!p.pca) {
    p.groups_out = groups;
    p.out_dims = dims;
    return p;
  }
  Eigen::MatrixXd xn(n, dims);
  for (size_t i = 0; i < n; ++i)
    for (uint32_t d = 0; d < dims; ++d) xn(i, d) = (x[i * dims + d] - p.offset[d]) * p.scale[d];
  std::vector<Eigen::VectorXd> columns;
  std::vector<uint32_t> column_first;
  uint32_t first = 0;
  for (uint32_t g : groups) {
    fit_group_pca(p, xn, first, g, pca, columns, column_first);
    first += g;
  }
  p.out_dims = uint32_t(columns.size());
  p.components.assign(size_t(dims) * p.out_dims, 0.0);
  for (uint32_t k = 0; k < p.out_dims; ++k)
    for (Eigen::Index d = 0; d < columns[k].size(); ++d)
      p.components[(column_first[k] + d) * p.out_dims + k] = columns[k][d];
  return p;
}

std::vector<float> Preprocessor::apply_cpu(std::span<const float> x) const {
  if (x.size() % in_dims)
    throw std::invalid_argument("input has " + std::to_string(x.size()) +
                                " values, not a multiple of the model's " +
                                std::to_string(in_dims) + " columns");
  const size_t n = x.size() / in_dims;
  std::vector<float> y(n * out_dims);
  std::vector<double> row(in_dims);
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t d = 0; d < in_dims; ++d)
      row[d] = (double(x[i * in_dims + d]) - offset[d]) * scale[d] - mean[d];
    for (uint32_t k = 0; k < out_dims; ++k) {
      if (!pca) {
        y[i * out_dims + k] = float(row[k]);
        continue;
      }
      double acc = 0;
      for (uint32_t d = 0; d < in_dims; ++d) acc += row[d] * components[size_t(d) * out_dims + k];
      y[i * out_dims + k] = float(acc);
    }
  }
  return y;
}

nlohmann::json Preprocessor::to_json() const {
  nlohmann::json j = {{"normalisation", to_string(normalisation)},
                      {"in_dims", in_dims},
                      {"out_dims", out_dims},
                      {"groups_in", groups_in},
                      {"groups_out", groups_out},
                      {"offset", offset},
                      {"scale", scale},
                      {"pca", pca}};
  if (pca) {
    j["mean"] = mean;
    j["components"] = components;
    j["explained_variance"] = explained_variance;
    j["explained_variance_ratio"] = explained_variance_ratio;
  }
  return j;
}

Preprocessor Preprocessor::from_json(const nlohmann::json& j) {
  Preprocessor p;
  p.normalisation = parse_normalisation(j.at("normalisation").get<std::string>());
  p.in_dims = j.at("in_dims");
  p.out_dims = j.at("out_dims");
  p.groups_in = j.at("groups_in").get<std::vector<uint32_t>>();
  p.groups_out = j.at("groups_out").get<std::vector<uint32_t>>();
  p.offset = j.at("offset").get<std::vector<double>>();
  p.scale = j.at("scale").get<std::vector<double>>();
  p.pca = j.at("pca");
  p.mean.assign(p.in_dims, 0.0);
  if (p.pca) {
    p.mean = j.at("mean").get<std::vector<double>>();
    p.components = j.at("components").get<std::vector<double>>();
    p.explained_variance = j.at("explained_variance").get<std::vector<double>>();
    p.explained_variance_ratio = j.at("explained_variance_ratio").get<std::vector<double>>();
  }
  if (p.in_dims == 0 || p.offset.size() != p.in_dims || p.scale.size() != p.in_dims ||
      p.mean.size() != p.in_dims ||
      (p.pca && p.components.size() != size_t(p.in_dims) * p.out_dims) ||
      (!p.pca && p.out_dims != p.in_dims))
    throw std::invalid_argument("preprocessor: inconsistent sizes");
  return p;
}

PreprocessPass::PreprocessPass(Context& ctx, const Preprocessor& p)
    : in_dims_(p.in_dims), out_dims_(p.out_dims), project_(p.pca) {
  std::vector<float> a(in_dims_), c(in_dims_);
  for (uint32_t d = 0; d < in_dims_; ++d) {
    a[d] = float(p.scale[d]);
    c[d] = float(-p.offset[d] * p.scale[d] - p.mean[d]);
  }
  std::vector<float> w = project_ ? std::vector<float>(p.components.begin(), p.components.end())
                                  : std::vector<float>{0.0f};
  kernel_ = std::make_unique<Kernel>(ctx, "preprocess_pca", std::array<uint32_t, 3>{64, 1, 1});
  a_ = std::make_unique<Buffer<float>>(ctx, std::span<const float>(a));
  c_ = std::make_unique<Buffer<float>>(ctx, std::span<const float>(c));
  w_ = std::make_unique<Buffer<float>>(ctx, std::span<const float>(w));
}

void PreprocessPass::record(CommandList& list, const Buffer<float>& x, uint32_t rows,
                            Buffer<float>& y) {
  if (rows == 0) return;
  if (x.size() < size_t(rows) * in_dims_ || y.size() < size_t(rows) * out_dims_)
    throw std::invalid_argument("pca_project: buffer sizes do not match");
  list.dispatch(*kernel_, {&x, a_.get(), c_.get(), w_.get(), &y},
                PcaProjectPush{rows, in_dims_, out_dims_, project_ ? 1u : 0u}, {rows * out_dims_});
}

std::vector<float> preprocess_vulkan(Context& ctx, const Preprocessor& p, std::span<const float> x,
                                     Profiler* profiler) {
  if (x.size() % p.in_dims) throw std::invalid_argument("input is not rows x model columns");
  uint32_t rows = uint32_t(x.size() / p.in_dims);
  PreprocessPass pass(ctx, p);
  Buffer<float> bx(ctx, x), by(ctx, size_t(rows) * p.out_dims);
  CommandList list(ctx);
  list.begin();
  list.begin_region("pca_project");
  pass.record(list, bx, rows, by);
  list.end_region();
  list.end();
  list.run(profiler);
  return by.download();
}

}  // namespace vkt::classify
