// SPDX-License-Identifier: Apache-2.0
// Classifiers (issue 7) on the current device (VK_ICD_FILENAMES picks lavapipe here):
//   BM_PnnVulkan/form     PNN, 2,000 queries x 6,000 references x 14 dims, 4 classes, two sigma
//                         groups (10 + 4): the kernel-distance pass resubmitted (inputs resident)
//                         form 0: direct differences, 1: |x|^2 + |r|^2 - 2 x.r
//   BM_PnnVulkanEndToEnd  the same with upload, download and the host posteriors
//   BM_PnnCpu             the CPU reference (double)
//   BM_SvmVulkan          RBF-SVM with probabilities: 4,000 queries x 28 dims, ~1,500 SVs,
//                         4 classes; SvmPredictor (model resident): upload, kernel pass, download,
//                         decision values, coupling
//   BM_SvmVulkanOneShot   the same through svm_predict_vulkan (pipeline + SV upload per call)
//   BM_SvmLibsvm          libsvm's svm_predict_probability loop on the same data
//   BM_SvmCpu             our CPU reference (double kernel sums + the same coupling)
// Every Vulkan result is checked against the CPU reference / libsvm before timing.
// Run: bin/bench_classify --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <libsvm/svm.h>

#include <sys/resource.h>

#include <cmath>
#include <memory>
#include <random>

#include "host/classify/pnn.h"
#include "host/classify/svm.h"
#include "runtime/vkt.h"

namespace {

using namespace vkt::classify;

// CPU time of the whole process (all threads, lavapipe's workers included), in ms: on a shared
// 2-core VM the wall time depends on what else runs; this does not.
double process_cpu_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return (u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         (u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-3;
}

// Times the loop body and reports the process CPU time per iteration as a counter.
template <class F>
void timed_loop(benchmark::State& state, F&& body) {
  double start = process_cpu_ms();
  for (auto _ : state) body();
  state.counters["process_cpu_ms"] = (process_cpu_ms() - start) / double(state.iterations());
}

vkt::Context& context() {
  static auto ctx = std::make_unique<vkt::Context>();
  return *ctx;
}

struct Data {
  std::vector<float> x;
  std::vector<int32_t> y;
};

Data blobs(size_t n, uint32_t dims, int classes, double spread, uint32_t seed) {
  std::mt19937 rng(seed), centre_rng(99);
  std::normal_distribution<double> noise(0.0, spread);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> centres(size_t(classes) * dims);
  for (auto& c : centres) c = u(centre_rng);
  Data d;
  for (size_t i = 0; i < n; ++i) {
    int c = int(rng() % classes);
    d.y.push_back(c);
    for (uint32_t k = 0; k < dims; ++k) d.x.push_back(float(centres[c * dims + k] + noise(rng)));
  }
  return d;
}

struct PnnCase {
  PnnModel model;
  std::vector<float> queries;
};

const PnnCase& pnn_case() {
  static PnnCase c = [] {
    Data train = blobs(6000, 14, 4, 0.25, 1), test = blobs(2000, 14, 4, 0.25, 2);
    PnnCase pc;
    pc.model = pnn_fit(train.x, 14, train.y, {10, 4}, {0.15, 0.2});
    pc.queries = test.x;
    return pc;
  }();
  return c;
}

void check_pnn(benchmark::State& state, const PnnPrediction& got, bool must_pass = true) {
  static PnnPrediction ref = pnn_predict_cpu(pnn_case().model, pnn_case().queries);
  double err = 0;
  for (size_t i = 0; i < ref.posteriors.size(); ++i)
    err = std::max(err, double(std::fabs(got.posteriors[i] - ref.posteriors[i])));
  state.counters["max_posterior_err"] = err;
  // The expansion form is timed for comparison and its error reported, not required to pass.
  if (must_pass && !(err < 1e-5))
    state.SkipWithError("PNN posteriors differ from the CPU reference");
}

void BM_PnnVulkan(benchmark::State& state) {
  auto& ctx = context();
  const auto& c = pnn_case();
  const uint32_t n = uint32_t(c.queries.size() / 14);
  KernelDistancePass pass(ctx, KernelMode::LogSum, c.model.refs, DistanceForm(state.range(0)));
  KernelRefsGpu refs(ctx, c.model.refs);
  auto scale = pnn_scale(c.model.groups, c.model.sigma);
  vkt::Buffer<float> q(ctx, std::span<const float>(c.queries)),
      s(ctx, std::span<const float>(scale));
  vkt::Buffer<float> out(ctx, size_t(n) * c.model.classes());
  out.fill_bytes(0xff);
  vkt::CommandList list(ctx);
  list.begin();
  pass.record(list, q, n, refs, s, out);
  list.end();
  list.run();
  auto f = out.download();
  check_pnn(state, pnn_from_log_sums(c.model, std::vector<double>(f.begin(), f.end())),
            state.range(0) == 0);
  timed_loop(state, [&] { list.run(); });
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_PnnVulkan)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PnnVulkanEndToEnd(benchmark::State& state) {
  auto& ctx = context();
  const auto& c = pnn_case();
  check_pnn(state, pnn_predict_vulkan(ctx, c.model, c.queries));
  timed_loop(state, [&] { benchmark::DoNotOptimize(pnn_predict_vulkan(ctx, c.model, c.queries)); });
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_PnnVulkanEndToEnd)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_PnnCpu(benchmark::State& state) {
  const auto& c = pnn_case();
  timed_loop(state, [&] { benchmark::DoNotOptimize(pnn_predict_cpu(c.model, c.queries)); });
}
BENCHMARK(BM_PnnCpu)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

struct SvmCase {
  SvmModel model;
  std::vector<float> queries;
  SvmPrediction libsvm;
};

const SvmCase& svm_case() {
  static SvmCase c = [] {
    // Overlapping classes so that about 1,500 of the 2,400 training rows become SVs.
    Data train = blobs(2400, 28, 4, 0.8, 3), test = blobs(4000, 28, 4, 0.45, 4);
    SvmCase sc;
    sc.model = svm_fit(train.x, 28, train.y, SvmParams{1.0, 0.0, 1});
    sc.queries = test.x;
    sc.libsvm = svm_predict_libsvm(sc.model, sc.queries);
    return sc;
  }();
  return c;
}

void BM_SvmVulkan(benchmark::State& state) {
  auto& ctx = context();
  const auto& c = svm_case();
  SvmPrediction got = svm_predict_vulkan(ctx, c.model, c.queries);
  double dec = 0, prob = 0;
  size_t same = 0;
  for (size_t i = 0; i < got.decision.size(); ++i)
    dec = std::max(dec, std::fabs(got.decision[i] - c.libsvm.decision[i]));
  for (size_t i = 0; i < got.probabilities.size(); ++i)
    prob = std::max(prob, std::fabs(got.probabilities[i] - c.libsvm.probabilities[i]));
  for (size_t i = 0; i < got.probability_labels.size(); ++i)
    same += got.probability_labels[i] == c.libsvm.probability_labels[i];
  state.counters["support_vectors"] = c.model.support_vectors();
  state.counters["max_decision_err"] = dec;
  state.counters["max_prob_err"] = prob;
  state.counters["label_agreement"] = double(same) / double(got.probability_labels.size());
  if (!(dec < 1e-4 && prob < 1e-4)) state.SkipWithError("SVM differs from libsvm");
  SvmPredictor predictor(ctx, c.model);
  SvmPrediction again = predictor.predict(c.queries);
  if (again.probabilities != got.probabilities)
    state.SkipWithError("the resident predictor differs");
  timed_loop(state, [&] { benchmark::DoNotOptimize(predictor.predict(c.queries)); });
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_SvmVulkan)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SvmLibsvm(benchmark::State& state) {
  const auto& c = svm_case();
  // Exactly the loop a libsvm user writes: nodes prepared once, svm_predict_probability timed.
  const uint32_t D = c.model.dims();
  const size_t n = c.queries.size() / D;
  std::vector<svm_node> nodes(n * (D + 1));
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t d = 0; d < D; ++d)
      nodes[i * (D + 1) + d] = {int(d + 1), double(c.queries[i * D + d])};
    nodes[i * (D + 1) + D] = {-1, 0.0};
  }
  std::vector<double> prob(c.model.classes());
  timed_loop(state, [&] {
    for (size_t i = 0; i < n; ++i)
      benchmark::DoNotOptimize(
          svm_predict_probability(c.model.raw(), &nodes[i * (D + 1)], prob.data()));
  });
  state.counters["support_vectors"] = c.model.support_vectors();
}
// The host side alone (decision values -> labels, Platt sigmoids, Wu-Lin-Weng coupling): part of
// both BM_SvmVulkan and libsvm's loop.
void BM_SvmCoupling(benchmark::State& state) {
  const auto& c = svm_case();
  timed_loop(state, [&] {
    SvmPrediction p;
    p.decision = c.libsvm.decision;
    svm_finish_prediction(c.model, p);
    benchmark::DoNotOptimize(p);
  });
}
BENCHMARK(BM_SvmCoupling)->Unit(benchmark::kMillisecond)->UseRealTime();

// One-shot: pipeline creation, support-vector upload and all, per call.
void BM_SvmVulkanOneShot(benchmark::State& state) {
  auto& ctx = context();
  const auto& c = svm_case();
  timed_loop(state, [&] { benchmark::DoNotOptimize(svm_predict_vulkan(ctx, c.model, c.queries)); });
  state.SetLabel(ctx.info().name);
}
BENCHMARK(BM_SvmVulkanOneShot)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK(BM_SvmLibsvm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

void BM_SvmCpu(benchmark::State& state) {
  const auto& c = svm_case();
  timed_loop(state, [&] { benchmark::DoNotOptimize(svm_predict_cpu(c.model, c.queries)); });
}
BENCHMARK(BM_SvmCpu)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
